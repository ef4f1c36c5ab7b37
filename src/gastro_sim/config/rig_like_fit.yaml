about: 'written by `ros2 run gastro_sim fit_paper` (gastro_sim/fit_paper.py): the rig_like plant (config/rig_like.yaml)
  with these effects fitted to Table 4 for the paper profile, per reading of u; residuals = log(sim /
  paper)'
settings:
  seed: 7
  duration_s: 30.0
  skip_s: 5.0
  max_nfev: 5
  diff_step: 0.08
  start:
  - 0.5
  - 0.5
  - 0.5
  - 0.5
free:
  orifice_conductance_m3_per_s_pa:
    low: 1.0e-10
    high: 1.0e-09
    log: true
    why: 'sonic conductance of valve + line: micro 3-port valve to 4 mm tubing'
  itv_hysteresis_pa:
    low: 0.0
    high: 2500.0
    log: false
    why: 'SMC ITV00x0 hysteresis: within 0.5 % F.S. (500 kPa)'
  rest_fluctuation_force_n:
    low: 0.0
    high: 0.5
    log: false
    why: 'Fig. 8''s fluctuations: up to ~0.3 mm at rest without tripping the motion check'
  closure_stiffness_n_per_m:
    low: 0.0
    high: 650.0
    log: false
    why: 'contact past closure: at most the opposing bellows'' own k_t'
residual_names:
- fh_sdre pa RMSE
- fh_sdre ma RMSE
- fh_sdre ta RMSE
- fl_lqr pa RMSE
- fl_lqr ma RMSE
- fl_lqr ta RMSE
- pd pa RMSE
- pd ma RMSE
- pd ta RMSE
- norm FL/FH-SDRE
- norm PD/FH-SDRE
fits:
  newton:
    values:
      orifice_conductance_m3_per_s_pa: 9.978439406253013e-10
      itv_hysteresis_pa: 2499.9734245115405
      rest_fluctuation_force_n: 0.4997744497428361
      closure_stiffness_n_per_m: 649.6942130791883
    coordinates:
    - 0.9990626244287039
    - 0.9999893698046163
    - 0.9995488994856722
    - 0.9995295585833667
    residuals:
    - 1.2569256042675163
    - 0.6208849599500842
    - 1.0655235594980685
    - 1.5183364030057624
    - 0.9197770034731436
    - 0.5953103218592862
    - 1.0906649150931396
    - 0.22520995686194897
    - -0.6989396134056988
    - -0.8817338168136071
    - 0.44162374022026357
    cost: 4.6538511143175265
    figures:
      fh_sdre:
        segment_rmse_mm:
          pa: 2.2493437379264885
          ma: 1.8233623699049717
          ta: 2.23481577050469
        mean_rmse_mm: 2.1025072927787165
        mean_control_norm: 140.86095525687196
      fl_lqr:
        segment_rmse_mm:
          pa: 3.149591373155178
          ma: 2.9352151404577613
          ta: 3.5183716914761924
        mean_rmse_mm: 3.201059401696377
        mean_control_norm: 71.86092226126902
      pd:
        segment_rmse_mm:
          pa: 1.9048015167437078
          ma: 1.7035165214595784
          ta: 2.232033578079791
        mean_rmse_mm: 1.9467838720943593
        mean_control_norm: 137.24502976900857
    evaluations: 25
    status: The maximum number of function evaluations is exceeded.
    prediction:
      sawtooth_rmse_mm:
        fh_sdre: 1.948267860151736
        fl_lqr: 3.4163920943961053
        pd: 1.9325367713100696
      food_norm:
        fh_sdre:
        - 140.86095525687196
        - 140.21265932559345
        - 140.8120601391838
        - 141.54250970548227
        fl_lqr:
        - 71.86092226126902
        - 67.23588574464019
        - 65.27360158719699
        - 63.38307357276178
        pd:
        - 137.24502976900857
        - 136.70394052613491
        - 137.58808164972163
        - 138.46474749010892
      food_rmse_mm:
        fh_sdre:
        - 2.1025072927787165
        - 2.1035667586776143
        - 2.1041194585456466
        - 2.10532630671745
        fl_lqr:
        - 3.201059401696377
        - 3.1541289838422437
        - 3.1339662139713664
        - 3.114612269327505
        pd:
        - 1.9467838720943593
        - 1.9992818304824935
        - 2.0012389102916237
        - 2.0033263175604645
  kilopascal:
    values:
      orifice_conductance_m3_per_s_pa: 1.312395766596625e-10
      itv_hysteresis_pa: 2498.8012551966654
      rest_fluctuation_force_n: 0.38117539309981513
      closure_stiffness_n_per_m: 322.5590201264531
    coordinates:
    - 0.11806482080979597
    - 0.9995205020786662
    - 0.7623507861996303
    - 0.4962446463483894
    residuals:
    - 1.317951756820308
    - 0.866273258745316
    - 1.1461000700936999
    - 1.4841147981134177
    - 0.9179774821018332
    - 0.5463680497318398
    - 1.3226371310959162
    - 0.5384058033740133
    - -0.5759334301762209
    - 0.022452815904355973
    - 0.4522188393380448
    cost: 4.86036205671703
    figures:
      fh_sdre:
        segment_rmse_mm:
          pa: 2.390887543670913
          ma: 2.330471369044502
          ta: 2.4223431268296065
        mean_rmse_mm: 2.3812340131816736
        mean_control_norm: 46.97626271505567
      fl_lqr:
        segment_rmse_mm:
          pa: 3.0436307143471835
          ma: 2.9299379077537244
          ta: 3.3503205331834174
        mean_rmse_mm: 3.1079630517614416
        mean_control_norm: 59.192118706851225
      pd:
        segment_rmse_mm:
          pa: 2.402116030955315
          ma: 2.330051809394373
          ta: 2.5241876080650902
        mean_rmse_mm: 2.4187851494715926
        mean_control_norm: 46.25789353812891
    evaluations: 17
    status: The maximum number of function evaluations is exceeded.
    prediction:
      sawtooth_rmse_mm:
        fh_sdre: 2.0914732241369376
        fl_lqr: 3.2274876631506224
        pd: 2.1001578420962104
      food_norm:
        fh_sdre:
        - 46.97626271505567
        - 47.1757873779523
        - 45.32631094260898
        - 45.40624524506891
        fl_lqr:
        - 59.192118706851225
        - 55.5484182675411
        - 53.83897624322962
        - 51.8324691174544
        pd:
        - 46.25789353812891
        - 46.461247520961884
        - 46.55073392824918
        - 46.63253062300961
      food_rmse_mm:
        fh_sdre:
        - 2.3812340131816736
        - 2.38844229157104
        - 2.4220315881808436
        - 2.4251379755490423
        fl_lqr:
        - 3.1079630517614416
        - 3.071792908526183
        - 3.054726758039753
        - 3.028087542430835
        pd:
        - 2.4187851494715926
        - 2.4249377088538697
        - 2.428070069320032
        - 2.431862490285544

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
      orifice_conductance_m3_per_s_pa: 9.998353843094032e-10
      itv_hysteresis_pa: 2488.7580588764836
      rest_fluctuation_force_n: 0.49999707895138823
      closure_stiffness_n_per_m: 649.9705216898699
    coordinates:
    - 0.9999285024289659
    - 0.9955032235505934
    - 0.9999941579027765
    - 0.9999546487536459
    residuals:
    - 1.2569057472587593
    - 0.6197646819779343
    - 1.0653637115343166
    - 1.5190212093019908
    - 0.920181715939551
    - 0.5961493432251386
    - 1.089955752173849
    - 0.2233978220817429
    - -0.699131783619275
    - -0.8793311091719332
    - 0.4394051300880181
    cost: 4.650734733919797
    figures:
      fh_sdre:
        segment_rmse_mm:
          pa: 2.249299073131643
          ma: 1.821320840960187
          ta: 2.2344585683041966
        mean_rmse_mm: 2.1016928274653424
        mean_control_norm: 140.88404617596834
      fl_lqr:
        segment_rmse_mm:
          pa: 3.1517489718423253
          ma: 2.936403299031768
          ta: 3.5213249192357003
        mean_rmse_mm: 3.2031590633699314
        mean_control_norm: 72.04559892714913
      pd:
        segment_rmse_mm:
          pa: 1.9034511810000356
          ma: 1.7004323152650445
          ta: 2.2316046889215624
        mean_rmse_mm: 1.9451627283955475
        mean_control_norm: 136.96332239337056
    evaluations: 25
    status: The maximum number of function evaluations is exceeded.
    prediction:
      sawtooth_rmse_mm:
        fh_sdre: 1.9481241492777015
        fl_lqr: 3.4180085991625067
        pd: 1.932380501213747
      food_norm:
        fh_sdre:
        - 140.88404617596834
        - 139.9662564830206
        - 140.56825259398536
        - 141.31624915573073
        fl_lqr:
        - 72.04559892714913
        - 67.39592941157737
        - 65.43293837912235
        - 63.54063496672836
        pd:
        - 136.96332239337056
        - 136.41612245522197
        - 137.30460263534957
        - 138.19090254895204
      food_rmse_mm:
        fh_sdre:
        - 2.1016928274653424
        - 2.102772372674446
        - 2.103276980172419
        - 2.1044747359297236
        fl_lqr:
        - 3.2031590633699314
        - 3.156045793311763
        - 3.1358371621693695
        - 3.1165091067791195
        pd:
        - 1.9451627283955475
        - 1.9979655534037775
        - 1.999880784842776
        - 2.0018759028399242
  kilopascal:
    values:
      orifice_conductance_m3_per_s_pa: 1.327563256406634e-10
      itv_hysteresis_pa: 2498.760633834182
      rest_fluctuation_force_n: 0.3820997736999355
      closure_stiffness_n_per_m: 453.4975599472708
    coordinates:
    - 0.12305522373003241
    - 0.9995042535336728
    - 0.764199547399871
    - 0.697688553765032
    residuals:
    - 1.317598925633587
    - 0.8657677062254977
    - 1.145899037855363
    - 1.485304014634866
    - 0.9187662220534002
    - 0.5473298167627465
    - 1.32247897164919
    - 0.5379427821567112
    - -0.5759517071434376
    - 0.02829776617851021
    - 0.4522108400222412
    cost: 4.8619417068102075
    figures:
      fh_sdre:
        segment_rmse_mm:
          pa: 2.3900441127846728
          ma: 2.3292934911361765
          ta: 2.421856206713761
        mean_rmse_mm: 2.3803979368782033
        mean_control_norm: 46.95250524496367
      fl_lqr:
        segment_rmse_mm:
          pa: 3.047252403337236
          ma: 2.9322497784497177
          ta: 3.3535443110283274
        mean_rmse_mm: 3.1110154976050937
        mean_control_norm: 59.508995852177286
      pd:
        segment_rmse_mm:
          pa: 2.4017361436550617
          ma: 2.3289731956989934
          ta: 2.5241414739925254
        mean_rmse_mm: 2.41828360444886
        mean_control_norm: 46.23412952851789
    evaluations: 17
    status: The maximum number of function evaluations is exceeded.
    prediction:
      sawtooth_rmse_mm:
        fh_sdre: 2.0911343117539833
        fl_lqr: 3.230312185232607
        pd: 2.0995815369740125
      food_norm:
        fh_sdre:
        - 46.95250524496367
        - 47.14555782560941
        - 45.30195457105858
        - 45.38264846991692
        fl_lqr:
        - 59.508995852177286
        - 55.78158520614985
        - 54.05301360918179
        - 52.001286404582466
        pd:
        - 46.23412952851789
        - 46.436358920607525
        - 46.53274951895373
        - 46.60924093630006
      food_rmse_mm:
        fh_sdre:
        - 2.3803979368782033
        - 2.387725905103566
        - 2.4215198136579503
        - 2.4245906645251574
        fl_lqr:
        - 3.1110154976050937
        - 3.0745079187698767
        - 3.056936524714695
        - 3.0293721797203514
        pd:
        - 2.41828360444886
        - 2.424421671588935
        - 2.4275574113051523
        - 2.4312724374191146

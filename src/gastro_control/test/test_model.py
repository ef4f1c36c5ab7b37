"""The nominal model against independent references: geometry by quadrature, stiff ODE by Radau."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

from gastro_control.model import (
    ChannelModel,
    ModelError,
    RispaParameters,
    build_channel_models,
    inertia_coefficient,
    polar_inertia,
    zoh_discretization,
)
from gastro_description.rig import load_rig

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'


@pytest.fixture(scope='module')
def rig():
    return load_rig(RIG_FILE)


def test_units_are_table_3_in_mm_n_s(rig) -> None:
    params = RispaParameters.from_rig(rig)
    # Table 3 as printed: 0.65 N/mm, 1 N.s/mm, 0.68 N.mm/rad, 1.9 N.mm.s/rad; 1 g = 1e-6 N.s^2/mm.
    assert params.k_t == pytest.approx(0.65)
    assert params.c_t == pytest.approx(1.0)
    assert params.k_theta == pytest.approx(0.68)
    assert params.c_theta == pytest.approx(1.9)
    assert params.mass == pytest.approx(1e-6)
    # The physical time constant m / c_t is 1 us in any consistent unit system.
    assert params.mass / params.c_t == pytest.approx(1e-3 / 1000.0)


def test_paper_constant_is_the_five_bellows_centroid() -> None:
    # Eq. 3 prints 0.38; (2 sin(a) / (3 a))^2 at a = pi/5 is 0.389.
    assert inertia_coefficient(5) == pytest.approx(0.38, abs=0.01)
    assert inertia_coefficient(4) < inertia_coefficient(5) < inertia_coefficient(6)
    with pytest.raises(ModelError):
        inertia_coefficient(1)


@pytest.mark.parametrize('bellows,radius_mm,r_mm', [(5, 31.0, 6.0), (6, 29.5, 14.0),
                                                    (4, 31.0, 0.5)])
def test_polar_inertia_is_the_annular_sector_moment_about_its_centroid(
        bellows, radius_mm, r_mm) -> None:
    # Independent reference: a uniform annular sector r..R, half-angle alpha, of mass m, integrated
    # numerically in polar coordinates; its polar moment about its own centroid.
    alpha = math.pi / bellows
    mass = 1.0
    area = alpha * (radius_mm ** 2 - r_mm ** 2)
    density = mass / area

    def moment(f):
        value, _ = integrate.dblquad(lambda rho, phi: f(rho, phi) * rho * density,
                                     -alpha, alpha, r_mm, radius_mm, epsabs=1e-12, epsrel=1e-12)
        return value

    centroid_x = moment(lambda rho, phi: rho * math.cos(phi)) / mass
    about_origin = moment(lambda rho, phi: rho * rho)
    expected = about_origin - mass * centroid_x ** 2
    assert polar_inertia(r_mm, radius_mm=radius_mm, bellows=bellows, mass=mass) == \
        pytest.approx(expected, rel=1e-9)


def test_channel_models_follow_the_rig(rig) -> None:
    models = build_channel_models(rig)
    assert [model.name for model in models] == list(rig.channel_names)
    by_name = {model.name: model for model in models}
    assert by_name['pa1'].bellows_per_rispa == (5, 4)
    assert by_name['ma1'].bellows == 12
    assert by_name['ta3'].bellows == 6
    assert by_name['pa1'].radius_mm == (31.0, 31.0)
    assert by_name['ta2'].radius_mm == (29.0,)
    assert by_name['ma2'].state_size == 48


def test_radial_rows_do_not_depend_on_the_state(rig) -> None:
    model = build_channel_models(rig)[0]
    n = model.bellows
    rng = np.random.default_rng(1)
    reference_a, reference_b = model.state_matrices(np.zeros(4 * n))
    for _ in range(5):
        x = rng.uniform(-6.0, 12.0, 4 * n)
        a, b = model.state_matrices(x)
        radial = np.r_[0:n, 2 * n:3 * n]
        np.testing.assert_array_equal(a[radial], reference_a[radial])
        np.testing.assert_array_equal(b, reference_b)
        angular = np.r_[3 * n:4 * n]
        # ... while the angular inertia does move with r.
        assert not np.allclose(a[angular], reference_a[angular])
    block = model.radial_block()
    np.testing.assert_array_equal(block.a, reference_a[np.ix_([0, 2 * n], [0, 2 * n])])
    np.testing.assert_array_equal(block.b[:, 0], reference_b[[0, 2 * n], 0])


def test_state_shape_is_checked(rig) -> None:
    model = build_channel_models(rig)[0]
    with pytest.raises(ModelError, match='entries'):
        model.state_matrices(np.zeros(3))


def test_course_must_stay_inside_the_segment_radius(rig) -> None:
    model = build_channel_models(rig)[0]
    with pytest.raises(ModelError):
        polar_inertia(40.0, radius_mm=31.0, bellows=5, mass=1.0)
    assert isinstance(model, ChannelModel)


def test_exact_discretization_of_the_stiff_full_model_matches_radau(rig) -> None:
    # ta2: 6 bellows, 24 states, poles from -1e6 (radial) and -1.8e4 (angular) to -0.36 1/s.
    model = next(m for m in build_channel_models(rig) if m.name == 'ta2')
    n = model.bellows
    x0 = np.zeros(4 * n)
    x0[:n] = 2.0                     # 2 mm from neutral
    x0[n:2 * n] = 0.05               # some lateral angle
    a, b = model.state_matrices(x0)  # frozen at x0 (Eq. 1 at one instant)
    force_n = 1.3
    dt = 0.005
    ad, bd = zoh_discretization(a, b, dt)
    assert np.all(np.isfinite(ad)) and np.all(np.isfinite(bd))
    x = x0.copy()
    for _ in range(200):                 # one second
        x = ad @ x + bd[:, 0] * force_n
    solution = integrate.solve_ivp(lambda t, y: a @ y + b[:, 0] * force_n, (0.0, 1.0), x0,
                                   method='Radau', jac=a, rtol=1e-11, atol=1e-13)
    assert solution.success
    np.testing.assert_allclose(x, solution.y[:, -1], rtol=1e-7, atol=1e-10)
    # The slow radial pole: r -> F/k_t with time constant c_t/k_t.
    expected_r = force_n / 0.65 + (2.0 - force_n / 0.65) * math.exp(-0.65 / 1.0 * 1.0)
    assert x[0] == pytest.approx(expected_r, rel=1e-5)


def test_zoh_rejects_bad_step() -> None:
    with pytest.raises(ModelError):
        zoh_discretization(np.eye(2), np.ones((2, 1)), 0.0)

import numpy as np
import pytest

from squeal_model import InitialCondition, ModelParameters, case, case_names, initial_state
from squeal_model.physics.initial_conditions import static_equilibrium
from squeal_model.parameters import ValidationError

P = ModelParameters()
UD_SCALE = P.operating.angle_of_attack * P.operating.speed


def test_there_are_22_cases():
    names = case_names()
    assert len(names) == 22 == len(set(names))
    assert {"0L2", "V_0.01", "U_-0.5", "All_unstable_V2.0"} <= set(names)


@pytest.mark.parametrize("name", [n for n in case_names() if not n.startswith("U_")])
def test_velocity_cases_give_the_contact_velocity(base, name):
    q0, v0 = initial_state(name, base, P)
    assert np.all(q0 == 0)
    assert base.phi @ v0 == pytest.approx(case(name).epsilon * UD_SCALE, rel=1e-12)


def test_modal_case_excites_only_its_modes(base):
    _, v0 = initial_state("0L3", base, P)
    assert np.flatnonzero(v0).tolist() == [base.index("0L3")]
    _, v0 = initial_state("All_unstable_V1.0", base, P)
    assert len(np.flatnonzero(v0)) == 10
    # equal contact-velocity share per mode: phi_i q_dot_i = u_dot0 / n
    assert np.allclose((base.phi * v0)[v0 != 0], UD_SCALE / 10, rtol=1e-12)


def test_displacement_case_scales_the_static_point(base):
    q0, v0 = initial_state("U_0.5", base, P)
    q_st, u_st, _, _ = static_equilibrium(base, P)
    assert np.allclose(q0, 0.005 * q_st) and np.all(v0 == 0)
    assert base.phi @ q0 == pytest.approx(0.005 * u_st)


def test_custom_conditions(base):
    ic = InitialCondition("modal", 0.7, ("0L7", 22, "0L8"), "mine")
    _, v0 = initial_state(ic, base, P)
    assert base.phi @ v0 == pytest.approx(0.7 * UD_SCALE)
    with pytest.raises(ValidationError, match="twice"):
        initial_state(InitialCondition("modal", 0.1, ("0L7", 28)), base, P)


def test_bad_conditions_are_named():
    with pytest.raises(ValidationError, match="'nope'"):
        case("nope")
    with pytest.raises(ValidationError) as exc:
        InitialCondition("bogus", float("nan")).validate()
    assert len(exc.value.problems) == 2

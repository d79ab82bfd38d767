"""graspopt.model.symbolic (CasADi SX forward kinematics) against Pinocchio, numpy and differences.

Every check builds its casadi.Function once and evaluates it with ``.map(N)``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from graspopt.errors import FrameNotFound, HandModelError, InvalidInput
from graspopt.model.chain import frame_chain
from graspopt.model.kinematics import forward, frame_jacobian
from graspopt.model.symbolic import (
    SymbolicPlacement,
    fk_function,
    frame_jacobian_sx,
    frame_placement_sx,
)

from helpers import PROTOTYPE_URDF, allegro_urdf, random_configurations

N_SAMPLES = 1000
TOL = 1e-12


# A general (Rodrigues) revolute axis, an unaligned prismatic axis, rpy origins, a frame behind
# a fixed joint, and a continuous joint first in q (nq = 2, nv = 1) on another branch, so the
# tool chain has idx_q != idx_v. Limits in rad or m.
_LIM = '<limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>'
MIXED_URDF = f"""<robot name="mixed_sx">
  <link name="base"/><link name="c1"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="tool"/>
  <joint name="a_spin" type="continuous"><parent link="base"/><child link="c1"/>
    <axis xyz="1 0 0"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.05 0.01 -0.02" rpy="-0.4 0.9 0.2"/><axis xyz="-0.2 0.7 0.4"/>{_LIM}</joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.04" rpy="0.3 0 0.6"/><axis xyz="0 0.6 -0.8"/>
    <limit lower="-0.05" upper="0.05" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.03 0 0" rpy="0 -0.5 0"/><axis xyz="0 -1 0"/>{_LIM}</joint>
  <joint name="tool_fixed" type="fixed"><parent link="l3"/><child link="tool"/>
    <origin xyz="0.02 -0.01 0.015" rpy="0.1 0.2 0.3"/></joint>
</robot>"""

MODELS = {
    "prototype": pin.buildModelFromUrdf(str(PROTOTYPE_URDF)),
    "allegro_right": pin.buildModelFromUrdf(str(allegro_urdf())),
    "mixed": pin.buildModelFromXML(MIXED_URDF),
}
UNSUPPORTED_FRAMES = {"mixed": {"a_spin", "c1"}}  # behind the continuous joint


def chain_frame_names(model_name: str) -> list[str]:
    model = MODELS[model_name]
    skip = UNSUPPORTED_FRAMES.get(model_name, set())
    return [f.name for f in model.frames if f.name not in skip]


def mapped(fn: ca.Function, qs: np.ndarray) -> dict[str, np.ndarray]:
    """Evaluate fn at the rows of qs with fn.map(N); outputs reshaped to (K, 3, N, ...)."""
    n = qs.shape[0]
    out = fn.map(n)(q=qs.T)
    k = fn.size1_out("p") // 3
    res = {
        "p": np.array(out["p"]).reshape(k, 3, n),
        "R": np.array(out["R"]).reshape(k, 3, n, 3),
    }
    if "J" in out:
        res["J"] = np.array(out["J"]).reshape(k, 3, n, fn.size2_out("J"))
    return res


@pytest.mark.parametrize("model_name", sorted(MODELS))
def test_fk_function_matches_pinocchio_for_every_frame(model_name):
    model = MODELS[model_name]
    data = model.createData()
    names = chain_frame_names(model_name)
    fn = fk_function(model, names, jacobian=True)
    qs = random_configurations(model, N_SAMPLES, seed=7)
    out = mapped(fn, qs)
    ids = [model.getFrameId(n) for n in names]
    err = {"p": 0.0, "R": 0.0, "J": 0.0}
    for s, q in enumerate(qs):
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        for k, f in enumerate(ids):
            jac = pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
            err["p"] = max(err["p"], np.abs(out["p"][k, :, s] - data.oMf[f].translation).max())
            err["R"] = max(err["R"], np.abs(out["R"][k, :, s, :] - data.oMf[f].rotation).max())
            err["J"] = max(err["J"], np.abs(out["J"][k, :, s, :] - jac).max())
    assert max(err.values()) <= TOL, err


def test_casadi_jacobian_matches_central_differences_and_numpy():
    """The AD Jacobian of the thumb tip against differences of the CasADi positions and
    against the analytic numpy Jacobian (graspopt.model.kinematics)."""
    model = MODELS["allegro_right"]
    chain = frame_chain(model, "link_15.0_tip")
    q = ca.SX.sym("q", model.nq)
    _, pos = frame_placement_sx(chain, q)
    fn = ca.Function("thumb", [q], [pos, frame_jacobian_sx(chain, q)], ["q"], ["p", "J"])
    qs = random_configurations(model, 200, seed=11)
    batch = fn.map(qs.shape[0])
    jac = np.array(batch(q=qs.T)["J"]).reshape(3, -1, model.nv).transpose(1, 0, 2)
    np.testing.assert_allclose(jac, frame_jacobian(chain, qs), rtol=0, atol=TOL)
    h = 1e-6  # [rad]; truncation ~h² ~ 1e-13, rounding ~1e-16 / h
    fd = np.zeros_like(jac)
    for step in chain.joints:
        dq = np.zeros(model.nq)
        dq[step.idx_q] = h
        plus = np.array(batch(q=(qs + dq).T)["p"]).T
        minus = np.array(batch(q=(qs - dq).T)["p"]).T
        fd[:, :, step.idx_v] = (plus - minus) / (2 * h)
    np.testing.assert_allclose(jac, fd, rtol=0, atol=1e-7)


def test_mixed_jacobian_columns_follow_idx_v():
    model = MODELS["mixed"]
    chain = frame_chain(model, "tool")
    assert chain.q_indices == (2, 3, 4) and chain.v_indices == (1, 2, 3)
    q = ca.SX.sym("q", model.nq)
    jac_sx = frame_jacobian_sx(chain, q)
    assert jac_sx.shape == (3, model.nv) == (3, 4)
    fn = ca.Function("j", [q], [jac_sx])
    qs = random_configurations(model, 50, seed=13)
    data = model.createData()
    for q_val in qs:
        ref = pin.computeFrameJacobian(model, data, q_val, chain.frame_id, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(np.array(fn(q_val)), ref[:3], rtol=0, atol=TOL)


def test_jacobian_sparsity_is_the_chains_columns():
    model = MODELS["prototype"]
    fn = fk_function(model, ["A_contact", "B_contact"], jacobian=True)
    sp = fn.sparsity_out("J")
    rows, cols = np.array(sp.get_triplet()[0]), np.array(sp.get_triplet()[1])
    assert set(cols[rows < 3]) <= {0, 1, 2, 3} and set(cols[rows >= 3]) <= {4, 5, 6, 7}


def test_function_interface_and_layout():
    model = MODELS["prototype"]
    fn = fk_function(model, ["A_contact", model.getFrameId("B_contact")])
    assert fn.name() == "fk" and fn.name_in() == ["q"] and fn.name_out() == ["p", "R"]
    assert fn.size_in("q") == (8, 1)
    assert fn.size_out("p") == (6, 1) and fn.size_out("R") == (6, 3)
    fn_j = fk_function(model, ["A_contact"], jacobian=True, name="fk_a")
    assert fn_j.name() == "fk_a" and fn_j.name_out() == ["p", "R", "J"]
    assert fn_j.size_out("J") == (3, 8)
    # rows 3k..3k+2 are frame k, matching the numpy path
    qs = random_configurations(model, 5, seed=17)
    out = mapped(fn, qs)
    for k, name in enumerate(["A_contact", "B_contact"]):
        rot, pos = forward(frame_chain(model, name), qs)
        np.testing.assert_allclose(out["p"][k].T, pos, rtol=0, atol=TOL)
        np.testing.assert_allclose(out["R"][k].transpose(1, 0, 2), rot, rtol=0, atol=TOL)


def test_mx_symbol_gives_the_same_placement():
    model = MODELS["mixed"]
    chain = frame_chain(model, "tool")
    q_sx, q_mx = ca.SX.sym("q", model.nq), ca.MX.sym("q", model.nq)
    pl_sx, pl_mx = frame_placement_sx(chain, q_sx), frame_placement_sx(chain, q_mx)
    assert isinstance(pl_sx, SymbolicPlacement)
    assert isinstance(pl_sx.rotation, ca.SX) and isinstance(pl_mx.rotation, ca.MX)
    jac_sx, jac_mx = frame_jacobian_sx(chain, q_sx), frame_jacobian_sx(chain, q_mx)
    f_sx = ca.Function("sx", [q_sx], [pl_sx.rotation, pl_sx.position, jac_sx])
    f_mx = ca.Function("mx", [q_mx], [pl_mx.rotation, pl_mx.position, jac_mx])
    q_val = random_configurations(model, 1, seed=19)[0]
    for a, b in zip(f_sx(q_val), f_mx(q_val), strict=True):
        np.testing.assert_allclose(np.array(a), np.array(b), rtol=0, atol=TOL)


def test_universe_frame_is_a_constant_placement():
    model = MODELS["prototype"]
    rot, pos = frame_placement_sx(frame_chain(model, 0), ca.SX.sym("q", model.nq))
    assert rot.is_constant() and pos.is_constant()
    np.testing.assert_array_equal(np.array(ca.DM(rot)), np.eye(3))
    np.testing.assert_array_equal(np.array(ca.DM(pos)), np.zeros((3, 1)))


# --- bad input -----------------------------------------------------------------------------


def test_bad_symbolic_inputs_raise():
    model = MODELS["prototype"]
    chain = frame_chain(model, "A_contact")
    with pytest.raises(InvalidInput, match=r"expected a casadi SX or MX column of size 8, got nd"):
        frame_placement_sx(chain, np.zeros(8))
    with pytest.raises(InvalidInput, match=r"expected shape \(8, 1\), got \(4, 1\)"):
        frame_placement_sx(chain, ca.SX.sym("q", 4))
    with pytest.raises(InvalidInput, match=r"expected shape \(8, 1\), got \(1, 8\)"):
        frame_placement_sx(chain, ca.SX.sym("q", 1, 8))
    with pytest.raises(InvalidInput, match="must be a purely symbolic vector"):
        frame_jacobian_sx(chain, 2 * ca.SX.sym("q", 8))


def test_bad_frame_lists_raise():
    model = MODELS["prototype"]
    with pytest.raises(InvalidInput, match="non-empty sequence of frame names or ids, got \\[\\]"):
        fk_function(model, [])
    with pytest.raises(InvalidInput, match="non-empty sequence .* got 'A_contact'"):
        fk_function(model, "A_contact")  # type: ignore[arg-type]
    with pytest.raises(FrameNotFound, match="frame 'A_tip' not found"):
        fk_function(model, ["A_contact", "A_tip"])
    with pytest.raises(HandModelError, match="'a_spin' .* JointModelRUBX: a continuous joint"):
        fk_function(MODELS["mixed"], ["tool", "c1"])

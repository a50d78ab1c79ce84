"""Whole-body control on real robots in MuJoCo (floor contact, elliptic Coulomb cones,
μ = 0.7): Talos stands 10 s, holds its centre of mass, tracks a 10 cm circle with its hand
and absorbs a 20 N·s lateral push at the pelvis; Solo12 moves its trunk on a sinusoid with
its four point feet still; Talos tracks a desired internal tension between its feet.
Each test prints the numbers of issue 11 and asserts them. The scenes are
opspace.wholebody's (shared with `opspace demo` and the PlaCo/TSID benchmark)."""

import numpy as np

from opspace import wholebody as W
from opspace.wholebody import scene as S

PUSH_T, PUSH_DUR, PUSH_IMPULSE = 5.0, 0.2, 20.0


def test_talos_stands_reaches_and_absorbs_a_push_in_mujoco():
    sc = W.talos()
    L = W.run_talos(sc, 10.0, push_time=PUSH_T, push_duration=PUSH_DUR, push_impulse=PUSH_IMPULSE)
    m = W.talos_metrics(L, sc)
    print(f"\nTalos, 10 s in MuJoCo, push {PUSH_IMPULSE} N·s at t = {PUSH_T} s over {PUSH_DUR} s:")
    print(f"  base height: max deviation {m['base_height_dev'] * 100:.2f} cm (limit 2 cm)")
    print(f"  foot slip: max {m['slip_max'] * 1e3:.3f} mm (limit 1 mm), sole origin travel {m['travel_max'] * 1e3:.3f} mm")
    print(f"  centre of mass: max horizontal deviation {m['com_dev_stand'] * 1e3:.3f} mm before the push, {m['com_dev'] * 1e3:.2f} mm with it; "
          f"≥ {m['com_polygon_margin'] * 100:.1f} cm inside the support polygon")
    print(f"  friction: worst contact point |f_t|/(μ f_n) = {m['friction_ratio_max']:.3f}; per-foot margin μ f_n − |f_t| ≥ {m['margin_min'].round(1)} N")
    print(f"  hand: |ε₀| {m['hand_e0'] * 100:.1f} cm, max |ε − ε_ideal| / |ε₀| = {m['hand_vs_ideal'] * 100:.3f} % (limit 2 %)")
    print(f"  predicted vs measured force per foot: mean {m['force_error_mean'] * 100:.3f} %, max {m['force_error_max'] * 100:.3f} % (limit 5 %; "
          f"the push and the 0.8 s after it left out, with them max {m['force_error_max_push'] * 100:.1f} %)")
    assert m["base_height_dev"] < 0.02
    assert m["slip_max"] < 1e-3
    assert m["com_polygon_margin"] > 0.0 and m["com_dev_stand"] < 1e-3
    assert m["margin_min"].min() > 0.0  # every foot's force inside its cone (a contact point is, by MuJoCo's cone)
    assert m["hand_vs_ideal"] < 0.02
    assert m["force_error_max"] < 0.05


def test_solo12_trunk_follows_a_sinusoid_with_its_feet_still_in_mujoco():
    sc = W.solo12()
    L = W.run_solo12(sc, 10.0)
    m = W.solo12_metrics(L, sc)
    print("\nSolo12, 10 s in MuJoCo, trunk height (3 cm) and roll-pitch (0.1 rad) at 0.5 Hz:")
    print(f"  base height error max {m['height_error_max'] * 1e3:.3f} mm, orientation error max {m['rotation_error_max'] * 1e3:.3f} mrad")
    # slip at the contact; the foot origin (the ball's centre) also rolls by r θ
    print(f"  foot slip: max {m['slip_max'] * 1e3:.3f} mm (limit 1 mm), foot origin travel {m['travel_max'] * 1e3:.3f} mm")
    print(f"  centre of mass ≥ {m['com_polygon_margin'] * 100:.1f} cm inside the support polygon")
    print(f"  friction: worst contact |f_t|/(μ f_n) = {m['friction_ratio_max']:.3f}")
    print(f"  predicted vs measured force per foot: mean {m['force_error_mean'] * 100:.3f} %, max {m['force_error_max'] * 100:.3f} %")
    assert m["slip_max"] < 1e-3 and m["com_polygon_margin"] > 0.0
    assert m["friction_ratio_max"] < 1.0  # no point foot at the edge of its cone
    assert m["force_error_max"] < 0.05
    assert m["height_error_max"] < 1e-3 and m["rotation_error_max"] < 1e-2


def test_talos_tracks_a_desired_internal_tension_between_its_feet_without_changing_its_motion():
    """The virtual-linkage tension between the soles (t = ½ (f_R − f_L)·e_LR of the ground's
    forces) follows its desired value, steps included, in MuJoCo's measured forces and in
    the controller's prediction; the hand's error is that of the same run without a
    desired tension (the tension lives in the null space of the feet's resultant), and
    still obeys ε̈ + k_v ε̇ + k_p ε = 0."""
    T = 2.0
    pair = {(S.FEET[0], S.FEET[1]): 0.0}
    desired = lambda t: 0.0 if t < 0.5 else (-30.0 if t < 1.25 else 25.0)  # noqa: E731
    sc = W.talos(internal_forces=pair)
    L = W.run_talos(sc, T, push_impulse=0.0, tensions=desired)
    free = W.run_talos(W.talos(), T, push_impulse=0.0)
    t = L["t"]
    want = np.array([desired(x) for x in t])
    meas = W.measured_tension(L, sc)
    pred = L["tension"][:, 0]
    free_meas = W.measured_tension(free, sc)
    hand_gap = np.linalg.norm(L["err"] - free["err"], axis=1).max()
    m = W.talos_metrics(L)
    print(f"\nTalos, desired tension between the soles 0 → −30 → 25 N over {T} s:")
    print(f"  |predicted − desired| max {np.abs(pred - want).max():.2e} N; |MuJoCo − desired| max {np.abs(meas - want).max():.3f} N")
    print(f"  without a desired tension the MuJoCo tension spans [{free_meas.min():.2f}, {free_meas.max():.2f}] N")
    print(f"  hand error: max |ε_tension − ε_free| = {hand_gap * 1e6:.2f} µm; max |ε − ε_ideal| / |ε₀| = {m['hand_vs_ideal'] * 100:.3f} %")
    print(f"  foot slip max {m['slip_max'] * 1e3:.3f} mm, per-foot friction margin ≥ {m['margin_min'].round(1)} N")
    assert np.abs(pred - want).max() < 1e-6
    assert np.abs(meas - want).max() < 1.0
    assert np.abs(free_meas - 25.0).min() > 5.0 and np.abs(free_meas + 30.0).min() > 5.0  # the free run is elsewhere
    assert hand_gap < 1e-3 * np.linalg.norm(L["err"][0])
    assert m["hand_vs_ideal"] < 0.02 and m["slip_max"] < 1e-3 and m["margin_min"].min() > 0.0

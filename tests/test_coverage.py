"""The three kinds of constraint of the paper's Table 12 it leaves out -- stacking,
re-grasping, handing over -- as the shipped examples show them, on both backends
(docs/coverage.md)."""

import importlib.util

import pytest

import skelcsp
from skelcsp.backends.robot_files import package_installed
from skelcsp.schemas.errors import InputError
from skelcsp.schemas.load import builtin

EXAMPLES = builtin("examples")
BACKENDS = ["pybullet"] + (["dart"] if importlib.util.find_spec("dartpy") else [])
needs_pr2 = pytest.mark.skipif(not package_installed("example-robot-data"),
                               reason="needs example-robot-data: pip install 'skelcsp[robots]'")


def check(skeleton, scene, backend="pybullet"):
    return skelcsp.check(EXAMPLES / skeleton, scene=EXAMPLES / scene, backend=backend, seed=0)


# -- stacking ----------------------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
def test_a_tower_of_three_rests_block_on_block(backend):
    result = check("stack-tower.yaml", "stack-scene.yaml", backend)
    assert result.status == "feasible", result.reason
    b = result.bindings
    one, two = b["Ostack"]["xyz"], b["Ostack2"]["xyz"]
    # box2 on box1 (0.1 m tall, on table01 at 0.6 m), box3 on box2: each centred on the
    # one below, a millimetre above it.
    assert one[:2] == pytest.approx([0.85, 0.0], abs=1e-6) and two[:2] == pytest.approx(one[:2], abs=1e-6)
    assert one[2] == pytest.approx(0.6 + 0.1 + 0.05 + 0.002, abs=1e-6)
    assert two[2] == pytest.approx(one[2] + 0.1 + 0.001, abs=1e-6)
    # The base for the second stack is sampled around box2's placement.
    assert b["Bstack2"]["candidate"].startswith("ring of box2")


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_top_too_small_or_not_flat_is_infeasible_saying_so(backend):
    peg = check("stack-on-peg.yaml", "stack-unstable.yaml", backend)
    assert peg.status == "infeasible" and "Ostack" in peg.reason
    assert any("too small" in d and "peg" in d for d in peg.details)
    ball = check("stack-on-ball.yaml", "stack-unstable.yaml", backend)
    assert ball.status == "infeasible"
    assert any("sphere has no flat top" in d for d in ball.details)


def test_picking_up_what_carries_a_stack_is_refused_at_its_step(tmp_path):
    skeleton = tmp_path / "lift.yaml"
    tower = (EXAMPLES / "stack-tower.yaml").read_text().splitlines()
    skeleton.write_text("\n".join(tower[:tower.index("skeleton:") + 5]
                                  + ["  - MoveBaseForPickUp(robot, box1, Bstack, Breach2)",
                                     "  - PickUpGeneral(gripper, box1, Hinit, Hpre2, Hgrasp2, Hpost2)"]) + "\n")
    with pytest.raises(InputError) as e:
        skelcsp.compile_skeleton(skeleton, scene=EXAMPLES / "stack-scene.yaml")
    (p,) = e.value.problems
    assert p.field == "step 6" and "not stackedOn(above, box1)" in p.message
    assert "stackedOn(box2, box1) holds" in p.message and p.line == len(skeleton.read_text().splitlines())


def test_the_top_of_a_stack_is_picked_up_again_and_frees_its_support(tmp_path):
    skeleton = tmp_path / "unstack.yaml"
    skeleton.write_text("""skeleton:
  - MoveBaseForPickUp(robot, box2, Binit, Breach)
  - PickUpGeneral(gripper, box2, Hinit, Hpre, Hgrasp, Hpost)
  - MoveBaseForStack(robot, gripper, box2, box1, Breach, Bstack)
  - StackGeneral(gripper, box2, box1, Ostack, Hinit, Hlow, Hplace, Hret)
  - PickUpGeneral(gripper, box2, Hinit, Hpre2, Hgrasp2, Hpost2)
  - MoveBaseForPutDown(robot, gripper, box2, table01, Bstack, Bplace)
  - PutDownGeneral(gripper, box2, table01, Oplace, Hinit, Hlow2, Hplace2, Hret2)
  - MoveBaseForPickUp(robot, box1, Bplace, Breach2)
  - PickUpGeneral(gripper, box1, Hinit, Hpre3, Hgrasp3, Hpost3)
""")
    compiled = skelcsp.compile_skeleton(skeleton, scene=EXAMPLES / "stack-scene.yaml")
    # The second grasp of box2 is sampled around where it was stacked.
    assert compiled.model.variables["Hgrasp2"].domain[0].anchor == "Ostack"


# -- re-grasping -----------------------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
def test_a_regrasp_changes_a_top_grasp_for_a_side_one(backend):
    result = check("regrasp.yaml", "regrasp-scene.yaml", backend)
    assert result.status == "feasible", result.reason
    b = result.bindings
    assert b["Hgrasp"]["candidate"].startswith("top ") and b["Hgrasp2"]["candidate"].startswith("side ")
    # The put-down under the roof is the new grasp around the shelf placement.
    assert b["Hplace2"]["candidate"] == b["Hgrasp2"]["candidate"]


def test_without_the_regrasp_the_reason_names_the_grasp_held():
    result = check("regrasp-none.yaml", "regrasp-scene.yaml")
    assert result.status == "infeasible"
    assert "Hgrasp=top " in result.reason and "placeableHandPose" in result.reason
    # The one place pose that matches the top grasp fails on geometry (which part of the
    # shelf stops it depends on the base pose the explanation is given at); the others
    # do not match the grasp held.
    assert any("collides with roof" in d or "no IK solution" in d for d in result.details)
    assert all("collides with roof" in d or "no IK solution" in d or "the grasp held puts" in d
               for d in result.details if d.startswith(("1x", "2x", "3x")))


# -- handing over ----------------------------------------------------------------------------
@needs_pr2
@pytest.mark.parametrize("backend", BACKENDS)
def test_the_pr2_hands_the_bottle_from_right_to_left(backend):
    result = check("handover.yaml", "handover-scene.yaml", backend)
    assert result.status == "feasible", result.reason
    b = result.bindings
    # Both hands at the one exchange pose, a hand's breadth apart up the bottle.
    assert b["Hgive"]["xyz"][:2] == pytest.approx(b["Oexchange"]["xyz"][:2], abs=1e-6)
    assert b["Htake"]["xyz"][:2] == pytest.approx(b["Oexchange"]["xyz"][:2], abs=1e-6)
    assert abs(b["Htake"]["xyz"][2] - b["Hgive"]["xyz"][2]) == pytest.approx(0.1, abs=1e-6)


@needs_pr2
@pytest.mark.parametrize("backend", BACKENDS)
def test_a_receiving_hand_that_cannot_reach_is_named(backend):
    result = check("handover.yaml", "handover-blocked.yaml", backend)
    assert result.status == "infeasible"
    assert result.reason.startswith("no candidate of Htake satisfies receivingHandPose")
    assert any("l_" in d and "collides with cupboard" in d for d in result.details)

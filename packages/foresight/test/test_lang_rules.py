import pytest
from foresight.designators import an_action
from foresight.failures import DesignatorGroundingFailed
from foresight.geometry import Pose
from foresight.rules import RelaxingGroundings, RuleRegistry, action_grounding, relaxation_levels
from foresight.testing import make_fake_context


def test_fetching_grounding_order_and_next_grounding(fake, cup) -> None:
    ctx, pm = fake
    g = action_grounding(an_action(type="fetching", object=cup(pm)), ctx.reasoning(), ctx.deps.library.rules)
    first = g.next()
    assert set(first.properties) >= {
        "robot-location",
        "arm",
        "grasp",
        "gripper-opening",
        "reach-trajectory",
        "grasp-force",
        "lift-trajectory",
    }
    assert (first["arm"], first["grasp"]) == ("left", "back")
    assert first.parent is g.action
    seen = [(first["arm"], first["grasp"])] + [(d["arm"], d["grasp"]) for d in (g.next() for _ in range(7))]
    grasps = ["back", "front", "left-side", "right-side"]
    assert seen == [("left", x) for x in grasps] + [("right", x) for x in grasps]
    base = first["robot-location"]
    ninth = g.next()
    assert ninth["robot-location"] != base and (ninth["arm"], ninth["grasp"]) == ("left", "back")
    assert first["gripper-opening"] == 0.10 and first["grasp-force"] == 50.0


def test_next_different_skips_to_next_base(fake, cup) -> None:
    ctx, pm = fake
    g = action_grounding(an_action(type="fetching", object=cup(pm)), ctx.reasoning(), ctx.deps.library.rules)
    a = g.next()
    b = g.next_different("robot_location")
    assert b["robot-location"] != a["robot-location"] and b["arm"] == "left" and b["grasp"] == "back"


def test_constraints_restrict_candidates(fake, cup) -> None:
    ctx, pm = fake
    base = Pose.from_xy_yaw(0.9, 0.1, 0.0)
    action = an_action(type="fetching", object=cup(pm), arm="right", grasp="front", robot_location=base)
    g = action_grounding(action, ctx.reasoning(), ctx.deps.library.rules)
    only = g.next()
    assert (only["arm"], only["grasp"], only["robot-location"]) == ("right", "front", base)
    with pytest.raises(DesignatorGroundingFailed):
        g.next()
    bad = an_action(type="fetching", object=cup(pm), grasp="top")  # cups have no top grasp
    with pytest.raises(DesignatorGroundingFailed):
        action_grounding(bad, ctx.reasoning(), ctx.deps.library.rules).next()


def test_held_arm_is_not_a_candidate(fake, cup) -> None:
    ctx, pm = fake
    ctx.belief.set_held("left", "milk-1", "front")
    g = action_grounding(an_action(type="fetching", object=cup(pm)), ctx.reasoning(), ctx.deps.library.rules)
    assert {g.next()["arm"] for _ in range(4)} == {"right"}
    assert (
        list(
            action_grounding(
                an_action(type="fetching", object=cup(pm), arm="left"), ctx.reasoning(), ctx.deps.library.rules
            )
        )
        == []
    )


def test_rules_are_lazy_and_registry_is_explicit(fake, cup) -> None:
    ctx, _ = fake
    calls = []

    def counting(action, bindings, reasoning):
        for i in range(1_000_000):
            calls.append(i)
            yield i

    reg = RuleRegistry()
    reg.register("counting", "n", counting)
    g = action_grounding(an_action(type="counting"), ctx.reasoning(), reg)
    assert [g.next()["n"] for _ in range(3)] == [0, 1, 2]
    assert len(calls) == 3
    assert reg.rules_for("fetching") == [] and "fetching" in ctx.deps.library.rules.action_types()


def _arm_grasp_order(seed: int, order: str, cup_of) -> list[tuple[str, str]]:
    ctx, pm = make_fake_context(seed=seed, candidate_order=order)
    g = action_grounding(an_action(type="fetching", object=cup_of(pm)), ctx.reasoning(), ctx.deps.library.rules)
    return [(d["arm"], d["grasp"]) for d in (g.next() for _ in range(8))]


def test_sampled_candidate_order_depends_on_the_seed_and_repeats_for_it(cup) -> None:
    orders = {seed: _arm_grasp_order(seed, "sampled", cup) for seed in range(6)}
    assert all(orders[seed] == _arm_grasp_order(seed, "sampled", cup) for seed in orders)
    assert len({tuple(o) for o in orders.values()}) > 1
    # Sampled is a permutation of the same candidates; fixed is knowledge order.
    everything = sorted((a, g) for a in ("left", "right") for g in ("back", "front", "left-side", "right-side"))
    assert all(sorted(o) == everything for o in orders.values())
    fixed = _arm_grasp_order(4, "fixed", cup)
    assert fixed[:4] == [("left", g) for g in ("back", "front", "left-side", "right-side")]


def test_relaxing_groundings_drop_soft_constraints_in_order(fake, cup) -> None:
    ctx, pm = fake
    base = Pose.from_xy_yaw(0.9, 0.1, 0.0)
    prefer = an_action(arm="right", grasp="front", robot_location=base)
    action = an_action(type="fetching", object=cup(pm), prefer=prefer)
    levels = relaxation_levels(action, (("robot-location",), ("arm", "grasp")))
    assert [sorted(k for k in ("arm", "grasp", "robot-location") if k in d) for d in levels] == [
        ["arm", "grasp", "robot-location"],
        ["arm", "grasp"],
        [],
    ]
    g = RelaxingGroundings([action_grounding(d, ctx.reasoning(), ctx.deps.library.rules) for d in levels])
    first = g.next()
    assert (first["arm"], first["grasp"], first["robot-location"]) == ("right", "front", base) and g.level == 0
    second = g.next()  # level 0 has one grounding: the next comes from level 1, a new base
    assert g.level == 1 and (second["arm"], second["grasp"]) == ("right", "front")
    assert second["robot-location"] != base
    third = g.next_different("robot-location")
    assert g.level == 1 and third["robot-location"] != second["robot-location"]
    assert relaxation_levels(an_action(type="fetching", object=cup(pm)), ()) == [
        an_action(type="fetching", object=cup(pm))
    ]


def test_a_preferred_value_refines_the_hard_one_until_relaxed(fake, cup) -> None:
    """A projection's target pose on the table replaces ``on table`` until the target is relaxed."""
    from foresight.designators import a_location
    from foresight.plans.delivering import RELAXATION

    _, pm = fake
    pose = Pose.from_xy_yaw(-1.2, 0.1, 0.0, z=0.8)
    base = Pose.from_xy_yaw(-0.6, 0.1, 3.14)
    prefer = an_action(target=a_location(pose=pose), robot_location=base)
    action = an_action(type="delivering", object=cup(pm), target=a_location(on="table"), prefer=prefer)
    levels = relaxation_levels(action, RELAXATION)
    assert [d["target"] for d in levels] == [a_location(pose=pose), a_location(pose=pose), a_location(on="table")]
    assert [d.get("robot-location") for d in levels] == [base, None, None]

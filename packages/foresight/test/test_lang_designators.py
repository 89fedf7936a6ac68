import json

from foresight.designators import Designator, a_location, an_action, an_object
from foresight.geometry import Pose


def test_paper_form_and_kebab_case() -> None:
    d = an_action(type="transporting", object=an_object(type="spoon"), target=a_location(right_of="bowl-1"))
    assert (
        str(d)
        == "(an action (type transporting) (object (an object (type spoon))) (target (a location (right-of bowl-1))))"
    )
    assert d.get("target").get("right_of") == "bowl-1"
    assert d.type == "transporting" and d.kind == "action"


def test_augmented_keeps_link_and_original_unchanged() -> None:
    d = an_action(type="fetching", object=an_object(type="cup"))
    g = d.augmented(arm="right", grasp_force=50.0)
    assert g.parent is d and g.origin is d
    assert g["arm"] == "right" and g["grasp-force"] == 50.0
    assert "arm" not in d
    gg = g.augmented(grasp="front")
    assert gg.origin is d and gg.parent is g
    assert "(arm right)" in str(gg) and "(grasp front)" in str(gg)


def test_none_properties_are_dropped_and_lists_frozen() -> None:
    d = an_action(type="reaching", arm=None, trajectory=[Pose(), Pose((1.0, 0.0, 0.0))])
    assert "arm" not in d
    assert isinstance(d["trajectory"], tuple)


def test_plain_data_round_trip_is_json_able() -> None:
    p = Pose.from_xy_yaw(1.0, 2.0, 0.5)
    d = an_action(type="navigating", location=p, obj=an_object(type="cup", location=a_location(pose=p)), ts=[p, p])
    data = json.loads(json.dumps(d.to_data()))
    back = Designator.from_data(data)
    assert back == d
    assert back["location"] == p
    assert back != d.augmented(arm="left")

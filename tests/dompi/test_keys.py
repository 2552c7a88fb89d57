import pytest

from dompi import keys


def test_key_layout(monkeypatch):
    monkeypatch.delenv("DOMPI_ROBOT", raising=False)
    assert keys.key("scan") == "dompi/r1/scan"
    assert keys.key("base/state", "amr7") == "dompi/amr7/base/state"
    assert keys.health_key("planner", "r2") == "dompi/r2/health/planner"


def test_robot_from_environment_wins(monkeypatch):
    monkeypatch.setenv("DOMPI_ROBOT", "r9")
    assert keys.robot_id("r1") == "r9"
    assert keys.key("odom") == "dompi/r9/odom"


@pytest.mark.parametrize("bad", ["", "a/b", "r*", "r 1", "x" * 65])
def test_bad_robot_ids_are_refused(bad):
    with pytest.raises(ValueError, match="robot id"):
        keys.key("scan", bad)


@pytest.mark.parametrize("bad", ["", "/scan", "scan/", "a//b", "**", "sc an"])
def test_bad_topics_are_refused(bad):
    with pytest.raises(ValueError, match="topic"):
        keys.key(bad, "r1")


def test_topic_of_inverts_key():
    assert keys.topic_of("dompi/r1/base/state") == "base/state"
    with pytest.raises(ValueError):
        keys.topic_of("other/r1/scan")

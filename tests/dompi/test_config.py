from dataclasses import dataclass

import pytest

from dompi import config
from dompi.config import ConfigError, param


def write(tmp_path, text):
    p = tmp_path / "params.yaml"
    p.write_text(text)
    return p


def test_repository_params_load_with_their_defaults():
    cfg = config.load(env={})
    assert cfg.robot == "r1"
    assert cfg.zenoh.mode == "client"
    assert cfg.zenoh.router == "tcp/127.0.0.1:7447"
    assert cfg.resolve(cfg.zenoh.router_config).exists()


def test_router_and_robot_environment_overrides(tmp_path):
    cfg = config.load(env={"DOMPI_ROUTER": "tcp/127.0.0.1:9999", "DOMPI_ROBOT": "amr2"})
    assert cfg.zenoh.router == "tcp/127.0.0.1:9999"
    assert cfg.robot == "amr2"


def test_generic_environment_override_is_parsed_as_yaml():
    cfg = config.load(env={"DOMPI__NODE__QUEUE_DEPTH": "32", "DOMPI__ZENOH__MODE": "peer"})
    assert cfg.node.queue_depth == 32
    assert cfg.zenoh.mode == "peer"


def test_errors_name_the_offending_key(tmp_path):
    p = write(tmp_path, "zenoh:\n  connect_retry_s: -1\n")
    with pytest.raises(ConfigError, match=r"params.yaml: zenoh.connect_retry_s must be > 0.0 \(got -1.0\)"):
        config.load(p, env={})
    p = write(tmp_path, "zenoh:\n  rooter: tcp/127.0.0.1:1\n")
    with pytest.raises(ConfigError, match=r"zenoh.rooter is not a known key \(known: certs, connect_retry_s"):
        config.load(p, env={})
    p = write(tmp_path, "zenoh:\n  mode: router\n")
    with pytest.raises(ConfigError, match=r"zenoh.mode must be one of \['client', 'peer'\]"):
        config.load(p, env={})
    p = write(tmp_path, "node:\n  queue_depth: many\n")
    with pytest.raises(ConfigError, match="node.queue_depth must be an integer"):
        config.load(p, env={})
    p = write(tmp_path, "planer: {}\n")
    with pytest.raises(ConfigError, match="planer is not a known section"):
        config.load(p, env={})
    p = write(tmp_path, "zenoh: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        config.load(p, env={})


def test_environment_errors_name_the_variable():
    with pytest.raises(ConfigError, match=r"DOMPI__ZENOH__MODE / params.yaml: zenoh.mode must be one of"):
        config.load(env={"DOMPI__ZENOH__MODE": "router"})
    with pytest.raises(ConfigError, match="DOMPI__NOPE__X: unknown section"):
        config.load(env={"DOMPI__NOPE__X": "1"})


def test_env_overrides_reach_inside_groups():
    from services.base_bridge.params import BaseBridgeParams
    cfg = config.load(env={"DOMPI__BASE_BRIDGE__CAN__CHANNEL": "socket://127.0.0.1:9",
                           "DOMPI__BASE_BRIDGE__LIMITS__V_MAX_MPS": "0.5"})
    p = cfg.section("base_bridge", BaseBridgeParams)
    assert p.can.channel == "socket://127.0.0.1:9" and p.can.interface == "socketcan"
    assert p.limits.v_max_mps == 0.5 and p.limits.w_max_rps == 1.5
    with pytest.raises(ConfigError, match="base_bridge.command_rate_hz is not a group"):
        config.load(env={"DOMPI__BASE_BRIDGE__COMMAND_RATE_HZ__X": "1"})
    with pytest.raises(ConfigError, match="DOMPI_ROUTER / params.yaml: zenoh.router must match"):
        config.load(env={"DOMPI_ROUTER": "127.0.0.1:7447"})


def test_missing_file_is_one_readable_error(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        config.load(tmp_path / "nope.yaml", env={})


@dataclass(frozen=True)
class _Params:
    temperature: float = param(0.1, gt=0.0)
    samples: int = param(2000, ge=1)


def test_service_sections_parse_with_bounds(tmp_path):
    p = write(tmp_path, "planner:\n  temperature: 0.3\n")
    assert config.load(p, env={}).section("planner", _Params) == _Params(temperature=0.3)
    p = write(tmp_path, "planner:\n  temperature: -1\n")
    with pytest.raises(ConfigError, match=r"params.yaml: planner.temperature must be > 0.0 \(got -1.0\)"):
        config.load(p, env={}).section("planner", _Params)


@pytest.mark.parametrize("key,value", [
    ("BASE_BRIDGE__CMD_TIMEOUT_S", ".inf"),        # a stale command would never time out
    ("PLANNER__LIMITS__V_MAX_MPS", ".inf"),
    ("PLANNER__LIMITS__V_MIN_MPS", ".nan"),
    ("SAFETY__MARGIN_M", ".nan"),
])
def test_non_finite_numbers_are_refused_naming_the_key(key, value):
    from dompi.safety import SafetyParams
    from services.base_bridge.params import BaseBridgeParams
    from services.planner.params import PlannerParams

    section = key.split("__")[0].lower()
    cls = {"base_bridge": BaseBridgeParams, "planner": PlannerParams, "safety": SafetyParams}[section]
    with pytest.raises(ConfigError, match="must be a finite number"):
        config.load(env={f"DOMPI__{key}": value}).section(section, cls)

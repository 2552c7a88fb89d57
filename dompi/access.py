"""Who may do what on the bus: each subject's rights, and the Zenoh router's access control
built from them.

One table (:data:`ROLES`, from the stack's description ``config/stack.yaml``) says what each
service does — the topics it puts, the topics it subscribes to, the liveliness tokens it
watches — and :func:`router_acl` turns it into the ``access_control`` section of a router's
config, with ``default_permission: deny``. Subjects are matched by their certificate's common
name (``dompi.certs``): ``<service>.<robot>`` may touch only ``dompi/<robot>/**``; ``viz`` and
``operator`` are site-wide. Each service also declares its own liveliness token
(``health/<service>``) and answers its stats queryable (``stats/<service>``) — and nobody else
may declare those, so no one can stand in for the planner towards the bridge.

A router that meshes with another router (the operator's, over TLS) sees that router's clients
as the router itself: the peer router's subject gets the union of the rights of the subjects
behind it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from . import keys, stack


@dataclass(frozen=True)
class Role:
    """What one service does on the bus (topics relative to ``dompi/<robot>/``)."""

    puts: tuple[str, ...] = ()
    subscribes: tuple[str, ...] = ()
    watches: tuple[str, ...] = ()       # services whose liveliness it follows
    queries_stats: bool = False         # asks other services for their counters
    site_wide: bool = False             # on every robot of the site, not one


def _roles() -> dict[str, Role]:
    """The services' rights from the stack's description, and the operator's tools."""
    roles = {s.name: Role(puts=s.puts, subscribes=s.subscribes, watches=s.watches, site_wide=s.site_wide)
             for s in stack.load().services.values()}
    # The operator's tools (dompi goal, nodes, stats, echo) and `dompi up`'s monitor: not a
    # process of the stack, a subject of the site.
    roles["operator"] = Role(puts=("goal",), subscribes=("**",), watches=("*",), queries_stats=True,
                             site_wide=True)
    return roles


ROLES: dict[str, Role] = _roles()


@dataclass
class _Rules:
    rules: list[dict] = field(default_factory=list)

    def add(self, rule_id: str, messages: list[str], flows: list[str], key_exprs: list[str],
            permission: str = "allow") -> str:
        self.rules.append({"id": rule_id, "messages": messages, "flows": flows,
                           "permission": permission, "key_exprs": key_exprs})
        return rule_id


def _grants(rules: _Rules, tag: str, role: Role, service: str, robots: list[str]) -> list[str]:
    """The rule ids that give ``role`` its rights on ``robots``."""
    ids = []

    def on(topics) -> list[str]:
        return [keys.key(t, r) if t != "**" else keys.every_topic(r) for r in robots for t in topics]

    def token(service: str, robot: str) -> str:
        return keys.health_pattern(robot) if service == "*" else keys.health_key(service, robot)

    if role.puts:
        # it puts; the router may tell it who listens (so its writes are not filtered away)
        ids.append(rules.add(f"{tag}-puts", ["put", "delete"], ["ingress"], on(role.puts)))
        ids.append(rules.add(f"{tag}-put-interest", ["declare_subscriber"], ["egress"], on(role.puts)))
    if role.subscribes:
        ids.append(rules.add(f"{tag}-subscribes", ["declare_subscriber"], ["ingress"], on(role.subscribes)))
        ids.append(rules.add(f"{tag}-receives", ["put", "delete"], ["egress"], on(role.subscribes)))
    if role.watches:
        health = [token(s, r) for r in robots for s in role.watches]
        ids.append(rules.add(f"{tag}-watches", ["declare_liveliness_subscriber", "liveliness_query"],
                             ["ingress"], health))
        ids.append(rules.add(f"{tag}-sees-tokens", ["liveliness_token", "reply"], ["egress"], health))
    if role.queries_stats:
        stats = [keys.stats_pattern(r) for r in robots]
        ids.append(rules.add(f"{tag}-asks-stats", ["query"], ["ingress"], stats))
        ids.append(rules.add(f"{tag}-stats-answers", ["reply", "declare_queryable"], ["egress"], stats))
    # its own liveliness token and stats queryable: a robot's service by its name; the site-wide
    # tools (dompi goal, nodes, stats, up's monitor) by tool name, any name but a service's
    if role.site_wide:
        tokens = [keys.health_pattern(r) for r in robots]
        stats = [keys.stats_pattern(r) for r in robots]
    else:
        tokens = [keys.health_key(service, r) for r in robots]
        stats = [keys.key(f"stats/{service}", r) for r in robots]
    ids.append(rules.add(f"{tag}-token", ["liveliness_token"], ["ingress"], tokens))
    ids.append(rules.add(f"{tag}-stats", ["declare_queryable", "reply"], ["ingress"], stats))
    ids.append(rules.add(f"{tag}-stats-asked", ["query"], ["egress"], stats))
    if role.site_wide:
        services = [s for s, other in ROLES.items() if not other.site_wide]
        ids.append(rules.add(f"{tag}-not-a-service", ["liveliness_token", "declare_queryable"],
                             ["ingress"],
                             [keys.health_key(s, r) for r in robots for s in services]
                             + [keys.key(f"stats/{s}", r) for r in robots for s in services],
                             permission="deny"))     # an explicit deny wins over the allow
    return ids


def router_acl(robots: list[str], peers: list[str] = ()) -> dict:
    """The ``access_control`` section for a router serving ``robots``: deny by default, each
    subject allowed exactly what :data:`ROLES` says. ``peers`` are the other routers meshed with
    this one, by certificate name: ``router.operator`` speaks for the operator's tools and view,
    ``router.<robot>`` for that robot's services."""
    for r in robots:
        keys.check_robot(r)
    rules = _Rules()
    subjects: list[dict] = []
    policies: list[dict] = []

    def subject(cn: str, grants: list[str]) -> None:
        tag = cn.replace(".", "-")
        subjects.append({"id": tag, "cert_common_names": [cn]})
        policies.append({"id": f"{tag}-policy", "subjects": [tag], "rules": grants})

    for service, role in ROLES.items():
        if role.site_wide:
            subject(service, _grants(rules, service, role, service, list(robots)))
        else:
            for r in robots:
                subject(f"{service}.{r}", _grants(rules, f"{service}-{r}", role, service, [r]))
    for cn in peers:
        tag = cn.replace(".", "-")
        kind, _, robot = cn.partition(".")
        if kind != "router" or not robot:
            raise ValueError(f"peer router {cn!r} must be named router.<robot> or router.operator")
        ids: list[str] = []
        if robot == "operator":
            for service in ("operator", "viz"):
                ids += _grants(rules, f"{tag}-{service}", ROLES[service], service, list(robots))
        else:
            keys.check_robot(robot)
            for service, role in ROLES.items():
                if not role.site_wide:
                    ids += _grants(rules, f"{tag}-{service}", role, service, [robot])
        subject(cn, ids)
    return {"enabled": True, "default_permission": "deny", "rules": rules.rules,
            "subjects": subjects, "policies": policies}

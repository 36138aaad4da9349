"""Where a run lives: the arguments an agent is started with, and the
iceoryx2 configuration of the run's domain built from them."""

import os
import sys

import iceoryx2 as iox2


class AgentArgumentError(Exception):
    """The agent was started without (or with bad) protocol arguments."""


class AgentArgs:
    """The run's domain (iceoryx2 prefix and root path), N and this robot's
    id. Immutable; a plain class, not a dataclass (see agent.Context)."""

    __slots__ = ("domain", "root", "robots", "id")

    def __init__(self, domain, root, robots, id):
        for name, value in (("domain", domain), ("root", root), ("robots", robots), ("id", id)):
            object.__setattr__(self, name, value)

    def __setattr__(self, name, value):
        raise AttributeError(f"AgentArgs is immutable: cannot set {name}")

    def __eq__(self, other):
        if not isinstance(other, AgentArgs):
            return NotImplemented
        return (self.domain, self.root, self.robots, self.id) == (other.domain, other.root, other.robots, other.id)

    def __hash__(self):
        return hash((self.domain, self.root, self.robots, self.id))

    def __repr__(self):
        return f"AgentArgs(domain={self.domain!r}, root={self.root!r}, robots={self.robots!r}, id={self.id!r})"

    def iceoryx_config(self):
        """The domain's iceoryx2 configuration, as every process of the run
        uses it: its own prefix and root path, and no dead-node scans (the
        orchestrator removes the whole domain when the run ends)."""
        config = iox2.config.default()
        config.global_cfg.prefix = iox2.FileName.new(self.domain)
        root = self.root if self.root.endswith("/") else self.root + "/"
        config.global_cfg.root_path = iox2.Path.new(root)
        config.global_cfg.node.cleanup_dead_nodes_on_creation = False
        config.global_cfg.node.cleanup_dead_nodes_on_destruction = False
        config.global_cfg.service.cleanup_dead_nodes_on_open = False
        return config


def parse_args(argv=None, environ=None):
    """The protocol's arguments, from `argv` (the orchestrator appends
    `--domain D --root R --robots N --id I` to an agent's command) or, for
    any that are missing, the environment (SWARM_DOMAIN, SWARM_ROOT,
    SWARM_ROBOTS, SWARM_ID). Other arguments are left to the agent.
    Returns (AgentArgs, the other arguments)."""
    environ = os.environ if environ is None else environ
    known, rest = _split_protocol_words(sys.argv[1:] if argv is None else argv)

    def value(name, env):
        v = known.get(name)
        if v is None:
            v = environ.get(env)
        if v is None or v == "":
            raise AgentArgumentError(
                f"no --{name} argument nor {env} variable: an agent is started by "
                "`swarm run` ([[agent]] in a scenario), which passes both"
            )
        return v

    def count(name, env):
        text = value(name, env)
        try:
            n = int(text)
        except ValueError:
            raise AgentArgumentError(f"--{name} {text!r} is not a whole number") from None
        if n < 1:
            raise AgentArgumentError(f"--{name} {n} must be at least 1")
        return n

    args = AgentArgs(
        domain=value("domain", "SWARM_DOMAIN"),
        root=value("root", "SWARM_ROOT"),
        robots=count("robots", "SWARM_ROBOTS"),
        id=count("id", "SWARM_ID"),
    )
    if args.id > args.robots:
        raise AgentArgumentError(f"--id {args.id} is outside 1..={args.robots}")
    return args, rest


#: The protocol's options (PROTOCOL.md "Arguments").
_OPTIONS = ("domain", "root", "robots", "id")


def _split_protocol_words(argv):
    """`argv` split into the protocol's options, {name: value} (`--id 3`
    or `--id=3`; the last one counts), and every other word, in order.
    By hand, not argparse: building a parser was a tenth of a Python
    agent's start-up CPU (BENCHMARKS.md "Python agents")."""
    known, rest = {}, []
    words = iter(argv)
    for word in words:
        name, equals, value = word[2:].partition("=")
        if not word.startswith("--") or name not in _OPTIONS:
            rest.append(word)
            continue
        if not equals:
            value = next(words, None)
            if value is None:
                raise AgentArgumentError(f"--{name} needs a value")
        known[name] = value
    return known, rest

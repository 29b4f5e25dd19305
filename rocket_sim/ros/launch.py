"""``rocket-sim launch FILE [name:=value ...]``: start the nodes of a ROS 2 YAML launch file where
``ros2 launch`` is not installed.

The subset of the YAML launch format the project's files use: ``arg`` (name, default), ``node`` (pkg,
exec, name, namespace, param as name/value or ``from`` a parameter file, remap from/to, on_exit:
shutdown), and the substitutions ``$(var NAME)`` and ``$(find-pkg-share PKG)``. Anything else is
refused with the file and the entry named. Ctrl-C, SIGTERM, the exit of an ``on_exit: shutdown`` node
or the failure of any node (a non-zero exit) stops every node with SIGINT (then SIGTERM, then SIGKILL
after a grace period each); a failure is the launch's exit status. Every node dies with the launcher
(Linux), so none outlives it even if it is killed.
"""
from __future__ import annotations

import ctypes
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Mapping
from pathlib import Path

import yaml

from rocket_sim.io.errors import InputError, read_yaml

NODE_KEYS = {"pkg", "exec", "name", "namespace", "param", "remap", "on_exit", "output"}
GRACE_S = 10.0


def package_share(package: str) -> Path:
    """The package's share directory: the ament index on a ROS install, else this source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(package))
    except (OSError, LookupError, ImportError):
        if package == "rocket_sim":
            return Path(__file__).resolve().parents[2]
        raise


def substitute(text: object, args: Mapping[str, str], path: Path) -> str:
    def one(match):
        kind, value = match.group(1), match.group(2).strip()
        if kind == "var":
            if value not in args:
                raise InputError(path, f"$(var {value})", "no such launch argument")
            return str(args[value])
        try:
            return str(package_share(value))
        except (OSError, LookupError, ImportError):
            raise InputError(path, f"$(find-pkg-share {value})", "package not found") from None
    return re.sub(r"\$\((var|find-pkg-share)\s+([^)]+)\)", one, str(text))


def parse(path: str | Path, overrides: dict[str, str]) -> list[tuple[str, list[str], bool]]:
    """[(name, argv, shutdown_on_exit)] of the file's nodes, with launch arguments applied."""
    path = Path(path)
    data = read_yaml(path, "launch file")
    if not isinstance(data, dict) or not isinstance(data.get("launch"), list):
        raise InputError(path, "launch", "expected a top-level 'launch' list")
    args, nodes = {}, []
    for k, entry in enumerate(data["launch"]):
        if not isinstance(entry, dict) or len(entry) != 1:
            raise InputError(path, f"launch[{k}]", "expected one of 'arg' or 'node'")
        (kind, body), = entry.items()
        if not isinstance(body, dict):
            raise InputError(path, f"launch[{k}].{kind}", "expected a mapping")
        if kind == "arg":
            if not isinstance(body.get("name"), str) or not body["name"]:
                raise InputError(path, f"launch[{k}].arg", "needs a 'name'")
            name = body["name"]
            args[name] = overrides.pop(name, body.get("default", ""))
        elif kind == "node":
            unknown = set(body) - NODE_KEYS
            if unknown:
                raise InputError(path, f"launch[{k}].node.{sorted(unknown)[0]}", "not supported by rocket-sim launch")
            nodes.append(_node(body, args, path, f"launch[{k}].node"))
        else:
            raise InputError(path, f"launch[{k}].{kind}", "not supported by rocket-sim launch (arg and node are)")
    if overrides:
        raise InputError(path, sorted(overrides)[0], "no such launch argument")
    return nodes


def _executable(name):
    beside = Path(sys.executable).parent / name
    return str(beside) if beside.exists() else shutil.which(name) or name


def _node(body, args, path, where):
    for key in ("pkg", "exec"):
        if not isinstance(body.get(key), str) or not body[key]:
            raise InputError(path, where, f"needs '{key}'")
    for k, remap in enumerate(body.get("remap", []) or []):
        if not isinstance(remap, dict) or not {"from", "to"} <= set(remap):
            raise InputError(path, f"{where}.remap[{k}]", "needs 'from' and 'to'")
    for k, param in enumerate(body.get("param", []) or []):
        if not isinstance(param, dict) or not ("from" in param or {"name", "value"} <= set(param)):
            raise InputError(path, f"{where}.param[{k}]", "needs 'name' and 'value', or 'from'")
    name = substitute(body.get("name", body["exec"]), args, path)
    argv = [_executable(body["exec"]), "--ros-args", "-r", f"__node:={name}"]
    if body.get("namespace"):
        argv += ["-r", f"__ns:={substitute(body['namespace'], args, path)}"]
    for remap in body.get("remap", []) or []:
        argv += ["-r", f"{substitute(remap['from'], args, path)}:={substitute(remap['to'], args, path)}"]
    for param in body.get("param", []) or []:
        if "from" in param:
            argv += ["--params-file", substitute(param["from"], args, path)]
        else:
            value = param["value"]
            value = substitute(value, args, path) if isinstance(value, str) else yaml.safe_dump(value).strip()
            if isinstance(param["value"], bool):
                value = "true" if param["value"] else "false"
            argv += ["-p", f"{param['name']}:={value if value != '' else chr(39) * 2}"]
    return name, argv, body.get("on_exit") == "shutdown"


def _die_with_parent():
    """In a child before exec: SIGTERM when the launcher dies (Linux), so no node outlives it."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _stop(processes):
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        alive = [p for p in processes if p.poll() is None]
        for p in alive:
            p.send_signal(sig)
        deadline = time.monotonic() + GRACE_S
        while any(p.poll() is None for p in alive) and time.monotonic() < deadline:
            time.sleep(0.05)


def run(path: str | Path, overrides: Mapping[str, str]) -> int:
    nodes = parse(path, dict(overrides))
    processes = []
    stopping = False

    def stop(*_):
        nonlocal stopping
        stopping = True

    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    status = 0
    try:
        for name, argv, _ in nodes:
            try:
                processes.append(subprocess.Popen(argv, preexec_fn=_die_with_parent))
            except OSError as exc:
                raise InputError(path, name, f"cannot start '{argv[0]}' ({exc.strerror})") from None
            print(f"[launch] started {name} (pid {processes[-1].pid})", flush=True)
        while not stopping:
            for (name, _, shutdown), proc in zip(nodes, processes):
                code = proc.poll()
                if code is not None and (shutdown or code != 0):
                    reason = "failed" if code != 0 else "exited"
                    print(f"[launch] {name} {reason} ({code}): shutting down", flush=True)
                    status, stopping = (status or code), True
            if all(p.poll() is not None for p in processes):
                break
            time.sleep(0.1)
    finally:
        _stop(processes)
    for (name, argv, _), proc in zip(nodes, processes):
        if "recorder" in Path(argv[0]).name:
            bag = next((a.split(":=", 1)[1] for a in argv if a.startswith("bag:=")), None)
            if bag and proc.returncode == 0:
                print(f"[launch] bag: {Path(bag).resolve()}", flush=True)
            elif bag:
                print(f"[launch] {name} failed: no bag", flush=True)
                status = status or proc.returncode or 1
    return status


def main(argv: list[str]) -> int:
    path, overrides = argv[0], {}
    for item in argv[1:]:
        if ":=" not in item:
            raise InputError(path, item, "launch arguments are name:=value")
        key, value = item.split(":=", 1)
        overrides[key] = value
    os.environ.setdefault("RCUTILS_COLORIZED_OUTPUT", "0")
    return run(path, overrides)

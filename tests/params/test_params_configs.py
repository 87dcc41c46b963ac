"""One verdict per parameters file: the sequencer node, ``fg stability`` and the host agree.

Every ROS 2 parameters file under ``configs/`` that reaches the sequencer is given to a
sequencer node, to ``fg stability`` and to a host. The node and the CLI use one model and
one check, so they must accept and refuse the same files for the same reason; the host,
which holds the experiment under the sequencer's own specs and leaves the cross-parameter
and stability rules to the sequencer, must never refuse a file the sequencer takes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from fg_nodes.boards.host import Host
from fg_nodes.boards.sequencer import Sequencer, SequencerError
from fg_nodes.cli import stability as stability_cli
from fg_nodes.params.sequencer import SequencerParams
from fg_nodes.paths import config_path
from fg_nodes.runtime.context import create_context
from fg_nodes.runtime.parameters import ParameterError, node_key_matches


def _params_files() -> list[Path]:
    root = config_path("")
    out = []
    for path in sorted(Path(root).rglob("*.yaml")):
        doc = yaml.safe_load(path.read_text())
        if not (isinstance(doc, dict) and doc):
            continue
        if all(isinstance(v, dict) and "ros__parameters" in v for v in doc.values()) and any(
            node_key_matches(str(k), "/sequencer") for k in doc
        ):
            out.append(path)
    return out


FILES = _params_files()


def _node_verdict(path: Path) -> str:
    """ "" if a sequencer node starts with ``path``, else its reason."""
    ctx = create_context([])
    try:
        node = Sequencer(context=ctx, cli_args=["--ros-args", "--params-file", str(path)])
    except (SequencerError, ParameterError) as exc:
        return str(exc) or type(exc).__name__
    finally:
        ctx.shutdown()
    del node
    return ""


def _cli_verdict(path: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    rc = stability_cli.main([str(path)])
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("verdict: "))
    return rc, line


def _host_verdict(path: Path) -> str:
    ctx = create_context([])
    try:
        args = ["--ros-args", "--params-file", str(path), "-p", "push_on_start:=false"]
        Host(context=ctx, cli_args=args)
    except (ParameterError, ValueError) as exc:
        return str(exc) or type(exc).__name__
    finally:
        ctx.shutdown()
    return ""


def test_the_files_cover_both_verdicts() -> None:
    """The table below is not vacuous: some files are taken and some refused."""
    verdicts = {p.name: _node_verdict(p) == "" for p in FILES}
    assert any(verdicts.values()) and not all(verdicts.values()), verdicts


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(config_path(""))))
def test_node_cli_and_host_agree(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    node = _node_verdict(path)
    rc, line = _cli_verdict(path, capsys)
    cli_accepts = line.startswith("verdict: the sequencer accepts")
    assert cli_accepts == (node == ""), (node, line)
    if node:
        # the same check refused it: the CLI names the test the node named
        test = node.split("sequencer: ", 1)[-1].split(" failed")[0]
        assert test in line, (node, line)
        assert rc in (1, 2)
    else:
        assert rc in (0, 1)  # 1: accepted only because allow_unstable_gains is true
    host = _host_verdict(path)
    assert not host or node, f"the host refuses what the sequencer takes: {host}"


def test_a_refused_value_is_refused_everywhere_with_its_name(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A value outside its spec, given to all three: each refuses naming the parameter."""
    bad: dict[str, Any] = {"nominal_twist_multiple": 9}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"/**": {"ros__parameters": bad}}))
    assert "nominal_twist_multiple" in _node_verdict(path)
    rc, line = _cli_verdict(path, capsys)
    assert rc == 2 and "nominal_twist_multiple" in line
    assert "nominal_twist_multiple" in _host_verdict(path)
    assert "nominal_twist_multiple" in SequencerParams.check_value("nominal_twist_multiple", 9)

"""The docs cannot go stale: generated tables, links and quoted commands checked against the code.

Oracles: the code itself (the graph contract's topics, the scenario dataclasses, the CLI's
argparse parser, the Makefile's rules, the packages' console scripts, the benchmark registry)
and the file tree.  Nothing here starts a process or a ROS node.

- the topic and sim-parameter tables (docs/graph.md) and the scenario-key tables
  (docs/scenarios.md) equal what ``tools/docs_tables.py`` generates now; independently of that script, every topic and every
  scenario key with its default appears, and every ``/edt/...`` name the docs mention is a
  topic of the contract;
- every relative link of README.md, CHANGELOG.md, docs/ and the package READMEs resolves,
  with its ``#anchor`` (GitHub's heading slugs);
- Python examples compile, YAML examples parse, and the scenario and sweep examples load through
  the project's strict loaders;
- every command quoted in a shell code block or an inline code span: ``./edt VERB --flag`` (the verb
  and each flag exist in the CLI), ``make TARGET`` (a rule of the Makefile), ``python -m MODULE``
  (the module exists; ``bench.run --only NAME``: a registered benchmark), ``ros2 run PKG EXE``
  (a console script of the package), and every repository file named;
- README.md is at most 150 lines and has a line for every verb; docs/cli.md a section for each;
  every field of a law's state and every analysis metric is explained.
"""

import ast
import dataclasses
import importlib.util
import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = sorted((ROOT / "docs").rglob("*.md"))
PACKAGE_READMES = sorted((ROOT / "src").glob("*/README.md"))
ALL_MD = [ROOT / "README.md", ROOT / "CHANGELOG.md"] + DOCS + PACKAGE_READMES
# top-level folders whose files are outputs, not part of the repository
OUTPUT_DIRS = {"runs", "build", "install", "log", ".cache", ".venv"}
README_MAX_LINES = 150


def _load_tool():
    spec = importlib.util.spec_from_file_location("docs_tables", ROOT / "tools/docs_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _rel(path):
    return path.relative_to(ROOT).as_posix()


# ------------------------------------------------------------------ markdown, without a library
FENCE = re.compile(r"^(\s*)(```|~~~)(.*)$")


def code_blocks(text, languages=None):
    """[(first line number, block text)] of the fenced code blocks, of ``languages`` only if
    given ("" is a block without a language)."""
    blocks, inside, start, lines, language = [], None, 0, [], ""
    for number, line in enumerate(text.splitlines(), 1):
        match = FENCE.match(line)
        if inside is None and match:
            inside, start, lines, language = match.group(2), number + 1, [], match.group(3).strip()
        elif inside is not None and line.strip().startswith(inside):
            if languages is None or language in languages:
                blocks.append((start, "\n".join(lines)))
            inside = None
        elif inside is not None:
            lines.append(line)
    return blocks


SHELL = {"bash", "sh", "shell", "console"}


def prose(text):
    """The text outside fenced code blocks."""
    out, inside = [], None
    for line in text.splitlines():
        match = FENCE.match(line)
        if inside is None and match:
            inside = match.group(2)
        elif inside is not None and line.strip().startswith(inside):
            inside = None
        elif inside is None:
            out.append(line)
    return "\n".join(out)


def inline_code(text):
    return re.findall(r"(?<!`)`([^`\n]+)`(?!`)", prose(text))


def links(text):
    """Targets of [text](target) links and ![images](target) outside code."""
    body = re.sub(r"`[^`\n]*`", "", prose(text))
    return re.findall(r"\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)", body)


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"`", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path):
    seen, out = {}, set()
    for line in prose(path.read_text()).splitlines():
        match = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if match:
            base = slug(match.group(1))
            count = seen.get(base, 0)
            out.add(base if count == 0 else f"{base}-{count}")
            seen[base] = count + 1
    return out


# --------------------------------------------------------------------------- commands quoted
def shell_commands(block):
    """Simple commands of a shell block: continuations joined, comments dropped, split at
    ``&&``, ``||``, ``;``, ``|`` and ``&``; each a list of words."""
    joined = re.sub(r"\\\n", " ", block)
    commands = []
    for line in joined.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        try:
            words = shlex.split(line, comments=True)
        except ValueError:
            continue
        current = []
        for word in words:
            if word in {"&&", "||", ";", "|", "&"}:
                commands.append(current)
                current = []
            elif word.endswith(";") or word.endswith("&"):
                current.append(word.rstrip(";&"))
                commands.append(current)
                current = []
            else:
                current.append(word)
        commands.append(current)
    return [c for c in commands if c]


def quoted_commands():
    """[(where, words)] of every command in the docs' code blocks and inline code spans."""
    found = []
    for path in ALL_MD:
        text = path.read_text()
        for line, block in code_blocks(text, SHELL):
            for words in shell_commands(block):
                found.append((f"{_rel(path)}:{line}", words))
        for span in inline_code(text):
            if re.match(r"(\./edt|make|python -m|ros2 run) ", span):
                for words in shell_commands(span):
                    found.append((f"{_rel(path)} `{span}`", words))
    return found


def _cli_options():
    """{verb: set of option strings} from the CLI's own parser."""
    from edt_sim_ros.cli.main import build_parser

    parser = build_parser()
    subparsers = next(a for a in parser._actions if a.choices and a.dest == "verb")
    return {verb: {s for action in sub._actions for s in action.option_strings}
            for verb, sub in subparsers.choices.items()}


def _make_targets():
    text = (ROOT / "Makefile").read_text()
    return set(re.findall(r"^([A-Za-z0-9_.-]+):(?!=)", text, re.M))


def _console_scripts(package):
    tree = ast.parse((ROOT / "src" / package / "setup.py").read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == "console_scripts":
                    names |= {ast.literal_eval(e).split("=")[0].strip() for e in value.elts}
    return names


def _bench_modules():
    tree = ast.parse((ROOT / "bench/run.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "MODULES"
                                                for t in node.targets):
            return set(ast.literal_eval(node.value))
    raise AssertionError("bench/run.py has no MODULES")


def _module_exists(name):
    relative = Path(*name.split("."))
    if (ROOT / relative.with_suffix(".py")).exists() or (ROOT / relative / "__init__.py").exists():
        return True
    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:
        return False


def _repo_paths(words):
    """The words that name a file of the repository (its first folder is one of the repo's)."""
    for word in words:
        word = word.split("=", 1)[-1] if word.startswith("--") else word
        word = re.sub(r":[A-Za-z_]\w*$", "", word)  # file.py:ClassName
        if "/" not in word or "$" in word or "*" in word or word.startswith(("/", "-", "http")):
            continue
        first = word.split("/")[0]
        if first in OUTPUT_DIRS or first in {".", ".."} or not (ROOT / first).is_dir():
            continue
        yield word


# --------------------------------------------------------------------------------- the tests
def test_docs_exist():
    names = {_rel(p) for p in DOCS}
    for required in ("docs/getting-started.md", "docs/cli.md", "docs/graph.md",
                     "docs/controllers.md", "docs/bags.md", "docs/scenarios.md",
                     "docs/analysis.md", "docs/sweeps-and-reproduction.md", "docs/model.md",
                     "docs/testing.md", "docs/benchmarks.md"):
        assert required in names, f"{required} is missing"
    assert (ROOT / "CHANGELOG.md").exists()
    for package in ("edt_sim_ros", "edt_controller_ros", "edt_msgs_py"):
        assert (ROOT / "src" / package / "README.md").exists(), f"{package} has no README.md"


@pytest.mark.parametrize("block", ["topics", "scenario-keys", "sim-parameters"])
def test_generated_tables_are_current(block):
    committed, generated = _load_tool().committed_and_generated(block)
    assert committed == generated, (
        f"the {block} table is stale: run python tools/docs_tables.py --write")


def test_topic_table_names_every_topic():
    from edt_msgs_py import topics

    text = (ROOT / "docs/graph.md").read_text()
    for topic in topics.ALL_TOPICS:
        assert f"| `{topic.name}`" in text and f"`{topic.type_string}`" in text, topic.name


def test_every_topic_the_docs_name_is_in_the_contract():
    from edt_msgs_py import topics

    known = {t.name for t in topics.ALL_TOPICS}
    for path in ALL_MD:
        if path.name == "CHANGELOG.md":  # history may name what has since been renamed
            continue
        for name in re.findall(r"(?<![\w/])/edt(?:/[a-z_]+)+", path.read_text()):
            assert name in known, f"{_rel(path)} names {name}, not a topic of the contract"


def test_scenario_tables_hold_every_key_with_its_default():
    tool = _load_tool()
    text = (ROOT / "docs/scenarios.md").read_text()
    from edt_sim_ros.core.scenario import Scenario

    def leaves(obj, prefix=""):
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            if dataclasses.is_dataclass(value):
                yield from leaves(value, f"{prefix}{f.name}.")
            else:
                yield f"{prefix}{f.name}", value

    for key, value in leaves(Scenario()):
        row = f"| `{key}` | `{tool._default_text(value)}` | {tool._unit(key, value)} |"
        assert row in text, f"docs/scenarios.md lacks {row}"


def test_controller_page_names_every_state_field():
    from edt_controller_ros.state import ControllerState

    text = (ROOT / "docs/controllers.md").read_text()
    for spec in dataclasses.fields(ControllerState):
        assert f"`{spec.name}`" in text, f"docs/controllers.md does not explain state.{spec.name}"


def test_analysis_page_names_every_metric():
    from edt_sim_ros.analysis import METRIC_KEYS

    text = (ROOT / "docs/analysis.md").read_text()
    for key in METRIC_KEYS:
        assert f"`{key}`" in text, f"docs/analysis.md does not explain the metric {key}"


@pytest.mark.parametrize("path", ALL_MD, ids=_rel)
def test_relative_links_resolve(path):
    for target in links(path.read_text()):
        if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
            continue
        file_part, _, anchor = target.partition("#")
        file = (path.parent / file_part).resolve() if file_part else path
        assert file.exists(), f"{_rel(path)}: link {target} -> {file_part} does not exist"
        assert ROOT in file.parents or file == ROOT, f"{_rel(path)}: {target} leaves the repo"
        if anchor:
            assert file.suffix == ".md", f"{_rel(path)}: anchor into a non-markdown file"
            assert anchor in anchors(file), (
                f"{_rel(path)}: link {target}: no heading #{anchor} in {_rel(file)}")


def test_quoted_commands_exist():
    options = _cli_options()
    targets = _make_targets()
    scripts = {p: _console_scripts(p) for p in ("edt_sim_ros", "edt_controller_ros")}
    bench = _bench_modules()
    problems = []
    for where, words in quoted_commands():
        head = words[0]
        if head == "./edt" and len(words) > 1 and not words[1].startswith("-") and not (
                words[1].isupper()):  # ./edt VERB: a placeholder
            verb = words[1]
            if verb not in options:
                problems.append(f"{where}: ./edt {verb}: no such verb")
                continue
            for word in words[2:]:
                flag = word.split("=", 1)[0]
                if flag.startswith("-") and flag not in options[verb] and not re.match(
                        r"-\d", flag):
                    problems.append(f"{where}: ./edt {verb} has no option {flag}")
        elif head == "make" and len(words) > 1:
            for target in words[1:]:
                if not target.startswith("-") and "=" not in target and target not in targets:
                    problems.append(f"{where}: make {target}: no such target")
        elif head in {"python", "python3"} and len(words) > 2 and words[1] == "-m":
            module = words[2]
            if not _module_exists(module):
                problems.append(f"{where}: python -m {module}: no such module")
            if module == "bench.run" and "--only" in words:
                name = words[words.index("--only") + 1]
                if name not in bench and name.isidentifier():
                    problems.append(f"{where}: bench.run --only {name}: not in bench.run.MODULES")
        elif head == "ros2" and len(words) > 3 and words[1] == "run":
            package, executable = words[2], words[3]
            if package in scripts and executable not in scripts[package]:
                problems.append(f"{where}: ros2 run {package} {executable}: no such executable")
        for path in _repo_paths(words):
            if not (ROOT / path).exists():
                problems.append(f"{where}: {path} does not exist")
    assert not problems, "\n".join(problems)


def test_code_examples_parse(tmp_path):
    """Python examples compile; YAML examples parse; the scenario example loads strictly."""
    import yaml

    from edt_sim_ros.core.scenario_loader import load_scenario
    from edt_sim_ros.sweep.spec import sweep_from_dict

    for path in ALL_MD:
        text = path.read_text()
        for line, block in code_blocks(text, {"python"}):
            compile(block, f"{_rel(path)}:{line}", "exec")
        for line, block in code_blocks(text, {"yaml"}):
            tree = yaml.safe_load(block)
            if path.name == "scenarios.md":
                file = tmp_path / f"scenario-{line}.yaml"
                file.write_text(block)
                load_scenario(file)
            elif path.name == "sweeps-and-reproduction.md":
                sweep_from_dict(tree, source=f"{_rel(path)}:{line}", base_dir=str(ROOT))


def test_files_named_in_prose_exist():
    problems = []
    for path in ALL_MD:
        for span in inline_code(path.read_text()):
            if " " in span:
                continue
            for name in _repo_paths([span]):
                if not (ROOT / name).exists():
                    problems.append(f"{_rel(path)}: `{span}` does not exist")
    assert not problems, "\n".join(problems)


def test_readme_is_short_and_names_every_verb():
    from edt_sim_ros.cli.main import VERBS

    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= README_MAX_LINES
    cli = (ROOT / "docs/cli.md").read_text()
    for verb in VERBS:
        assert re.search(rf"^\|? ?`?\./edt {verb}\b", text, re.M), f"README has no line for {verb}"
        assert re.search(rf"^## `?\./edt {verb}`?", cli, re.M), f"docs/cli.md has no section {verb}"


def test_the_shell_splitter():
    """The command extraction itself, on a known block (its own oracle: written by hand)."""
    block = ("./edt run case1 --controller on_off \\\n    --bag a.mcap &  # comment\n"
             "make demo && python -m bench.run --only oml\n")
    assert shell_commands(block) == [
        ["./edt", "run", "case1", "--controller", "on_off", "--bag", "a.mcap"],
        ["make", "demo"], ["python", "-m", "bench.run", "--only", "oml"]]
    assert slug("The `sim` node's parameters, and QoS") == "the-sim-nodes-parameters-and-qos"

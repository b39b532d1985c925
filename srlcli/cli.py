"""The ``srl`` command: ``srl <command> [hydra overrides]``, each command its own Hydra app.

This is the only place that turns errors into messages and exit codes: 0 done, 2 bad input (config,
arguments, artefacts, Ctrl-C), 1 a crash (with its traceback).
"""

from __future__ import annotations

import errno
import os
import re
import sys
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from omegaconf import DictConfig

from srlcli import stages
from srlcli.errors import SrlError
from srlcli.outcome import StageResult

EXIT_OK, EXIT_CRASH, EXIT_BAD_INPUT = 0, 1, 2


@dataclass(frozen=True)
class Command:
    entry: Callable[[DictConfig], StageResult]  # the command's one entry point; conf/<config>.yaml its config
    config: str
    summary: str


def _calibrate(cfg: DictConfig) -> StageResult:
    from srlcli import calibrate

    return calibrate.run(cfg)


def _sweep(cfg: DictConfig) -> StageResult:
    from srlcli import sweep

    return sweep.run(cfg)


def _pages(cfg: DictConfig) -> StageResult:
    from srlcli import pages

    return pages.run(cfg)


COMMANDS: dict[str, Command] = {
    "collect": Command(stages.collect, "collect",
                       "gather an SRL dataset in a room by random exploration with OU noise"),
    "train-srl": Command(stages.train_srl, "train_srl",
                         "train a state encoder on a dataset with robotic priors (prior sets 1-4, appendix D)"),
    "train-rl": Command(stages.train_rl, "train_rl",
                        "train DDPG to reach the target on the ground-truth or a learned state (algorithm 5)"),
    "evaluate": Command(stages.evaluate, "evaluate",
                        "metrics of an SRL run (GTC, KNN-MSE, PCs) and an RL run (hits, rewards)"),
    "plot": Command(stages.plot, "plot", "figures of an SRL run and an RL run, like the thesis's"),
    "compare": Command(stages.compare, "compare",
                       "SRL runs of one room side by side with their RL runs (recurrent vs not, tables E.1-E.4)"),
    "calibrate": Command(_calibrate, "calibrate",
                         "does DDPG on the ground truth solve a room? a verdict per seed (solved, learning to crash, "
                         "timing out, still improving, unreliable, not learned)"),
    "report": Command(stages.report, "report",
                      "results over seeds from sweep folders: IQM, 95% bootstrap intervals, the thesis beside them"),
    "sweep": Command(_sweep, "sweep",
                     "the whole pipeline as one job; with -m the experiment matrix and its summary table"),
    "archive": Command(stages.archive, "archive",
                       "the finished runs of sweep folders into the repository's archive (results/), one file a run"),
    "pages": Command(_pages, "pages",
                     "every results page made again from the archive (check=true: compare with the committed)"),
}


def usage() -> str:
    width = max(len(name) for name in COMMANDS)
    lines = ["usage: srl <command> [hydra overrides] [hydra flags: -m, --cfg job, --help, ...]", "",
             "commands:"]
    lines += [f"  {name:<{width}}  {cmd.summary}" for name, cmd in COMMANDS.items()]
    lines += ["", "examples:", "  srl collect env=small_square", "  srl collect env=l_shape samples=5000 seed=1",
              "  srl train-srl env=small_square priors=set3 encoder=late_fusion seed=0",
              "  srl train-rl env=small_square state=gt seed=0",
              "  srl train-rl env=large_square env.target=1 state=srl priors=set3",
              "  srl evaluate && srl plot",
              "  srl compare env=l_shape_one_color   (recurrent vs non-recurrent, side by side)",
              "  srl sweep +experiment=quick          (the whole pipeline, small sizes: make run)",
              "  srl sweep -m priors=set1,set2,set3,set4 env=small_square,l_shape hydra/launcher=joblib",
              "  srl report sweeps=[outputs/multirun/sweep]   (IQM and intervals over seeds)",
              "  srl archive sweeps=[outputs/multirun/sweep] name=my_matrix   (into results/my_matrix/)",
              "  srl calibrate env=l_shape     (does DDPG on ground truth solve the room?)",
              "  srl collect --help          (the command's config groups and keys)",
              "  srl collect --cfg job       (the composed config, without running)"]
    return "\n".join(lines)


def _err(message: str) -> None:
    print(message, file=sys.stderr)


def _one_line(exc: BaseException) -> str:
    """Returns a Hydra/OmegaConf error as one line: its first line, the cause's first line and the key."""
    from hydra.errors import MissingConfigException

    if isinstance(exc, MissingConfigException) and exc.options is not None and exc.missing_cfg_file:
        group, _, name = exc.missing_cfg_file.rpartition("/")
        options = sorted(o for o in exc.options if not o.endswith("_schema"))
        listed = f"unknown {group or 'config'} '{name}'; choose one of: {', '.join(options)}"
        return listed + _did_you_mean(name, options, 3)
    parts = [str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__]
    cause = exc.__cause__ or exc.__context__
    if cause is not None and str(cause).strip():
        parts.append(str(cause).strip().splitlines()[0])
        full_key = getattr(cause, "full_key", None)
        if full_key:
            parts.append(f"(key: {full_key}){_near_key(cause, full_key)}")
    return " ".join(parts)


def _did_you_mean(name: str, known: Sequence[str], n: int = 1, prefix: str = "") -> str:
    """"; did you mean <the closest of known>?" or "" when none is close."""
    from srlcli.schema.checks import closest

    near = closest(name, known, n)
    return f"; did you mean {', '.join(prefix + k for k in near)}?" if near else ""


def _near_key(cause: BaseException, full_key: str) -> str:
    """For a key the schema does not have (``priors.wieghts``): the schema's closest key, from its dataclass."""
    import dataclasses

    from omegaconf.errors import ConfigAttributeError, ConfigKeyError

    schema = getattr(cause, "object_type", None)
    if not isinstance(cause, ConfigKeyError | ConfigAttributeError) or not dataclasses.is_dataclass(schema):
        return ""
    parent, _, key = full_key.rpartition(".")
    return _did_you_mean(key, [f.name for f in dataclasses.fields(schema)], prefix=f"{parent}." if parent else "")


def run_command(name: str, args: Sequence[str]) -> int:
    """Runs one command as a Hydra app with ``args`` as its command line; returns the exit code."""
    import hydra
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    from srlcli.paths import conf_dir
    from srlcli.runtime import keep_freed_memory
    from srlcli.schema import register_schemas

    command = COMMANDS[name]
    keep_freed_memory()
    register_schemas()
    if name == "sweep" and "plan=true" in args:  # the matrix listed and costed, nothing run
        return _plan(list(args))
    # Let Hydra raise instead of printing its own multi-line report, so errors below become one line.
    user_wants_full_error = os.environ.get("HYDRA_FULL_ERROR") == "1"
    os.environ["HYDRA_FULL_ERROR"] = "1"
    hint = f"see `srl {name} --help` or `srl {name} --cfg job`"
    results: list[StageResult] = []  # the jobs run in this process, each with its failure, if any

    def task(cfg: DictConfig) -> float | None:
        # Bad input comes back as the result's failure: raised, Hydra would first print "Error executing job".
        try:
            result = command.entry(cfg)
        except SrlError as exc:
            result = StageResult(name, failure=exc)
        except OSError as exc:  # a read-only folder, a full disk: the user's to fix, said here in one line
            if exc.errno not in _FILESYSTEM_REFUSALS:
                raise
            result = StageResult(name, failure=SrlError(_cannot_write(exc, cfg.get("out_root"))))
        results.append(result)
        return result.value  # what an optimising sweeper (hydra/sweeper=optuna) reads

    app = hydra.main(version_base=None, config_path=str(conf_dir()), config_name=command.config)(task)
    saved_argv = sys.argv
    sys.argv = ["srl", *args]  # Hydra names the app after argv[0]; `-sc install=bash` completes `srl`
    try:
        with _held_multirun(name, args) as held:
            sys.argv = ["srl", *args, *(held.overrides if held else [])]
            app()
        # A multirun's jobs may have run in other processes (joblib) or machines (Slurm): their records count.
        failures = (held.failures() if held else []) or [r.failure for r in results if r.failure is not None]
        if failures:  # in a multirun every failed job is reported
            for exc in failures:
                _err(f"srl {name}: error: {exc}")
            return EXIT_BAD_INPUT
    except SrlError as exc:  # refused before any job ran (the multirun's folder is in use)
        _err(f"srl {name}: error: {exc}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        kept = {"train-rl": "its last checkpoint is kept: continue with resume=true",
                "train-srl": "the checkpoint of its last finished epoch is kept: continue with resume=true",
                "sweep": "finished stages are kept; an unfinished train-srl or train-rl continues with resume=true"}
        _err(f"srl {name}: interrupted; " + kept.get(name, "nothing half-written is kept"))
        return EXIT_BAD_INPUT
    except (HydraException, OmegaConfBaseException) as exc:
        if user_wants_full_error:
            raise
        _err(f"srl {name}: config error: {_without_learned_keys(_one_line(exc))}; {hint}")
        return EXIT_BAD_INPUT
    except SystemExit as exc:  # argparse inside Hydra (bad flags) exits 2 with its own message
        return int(exc.code or 0) if isinstance(exc.code, int) else EXIT_BAD_INPUT
    except Exception as exc:
        return _refused_or_crashed(name, exc, hint)
    finally:
        sys.argv = saved_argv
        if not user_wants_full_error:
            os.environ.pop("HYDRA_FULL_ERROR", None)
    return EXIT_OK


def _without_learned_keys(message: str) -> str:
    """A config error's message, where it is about a prior-set or encoder key under a ground-truth state (whose
    config has neither node) in words that say so."""
    found = re.search(r"Could not override '((priors|encoder)[^']*)'", message)
    if found is None or "No match in the defaults list" not in message and "not in 'TrainRlConfig'" not in message:
        return message
    return (f"{found.group(1)}: a ground-truth state reads no prior set and no encoder: drop the key, or train on "
            "a learned state (state=srl)")


def _refused_or_crashed(name: str, exc: Exception, hint: str) -> int:
    """The exit code of an exception no stage turned into a failure: bad input that only shows as a library's
    error (a full disk, a key inside a null node, Hydra's flags) is refused in one line; anything else is a bug."""
    if isinstance(exc, OSError) and exc.errno in _FILESYSTEM_REFUSALS:
        _err(f"srl {name}: error: {_cannot_write(exc)}")
        return EXIT_BAD_INPUT
    if isinstance(exc, AssertionError) and "Unexpected type for root" in str(exc):  # OmegaConf: a null node
        _err(f"srl {name}: config error: a key was set inside a node that is null here (a ground-truth state "
             f"has no priors and no encoder: drop their keys, or use state=srl); {hint}")
        return EXIT_BAD_INPUT
    if isinstance(exc, ValueError) and str(exc).startswith("Only one of --run, --multirun"):  # Hydra's flags
        _err(f"srl {name}: error: {exc}; drop -m to see one job's config with --cfg job, or list the "
             f"matrix's jobs with `srl {name} -m ... plan=true`")
        return EXIT_BAD_INPUT
    traceback.print_exc()
    _err(f"srl {name}: crashed (a bug: please report it with the traceback above)")
    return EXIT_CRASH


# A read-only folder, a permission denied, a full disk or quota: the user's to fix, not a bug.
_FILESYSTEM_REFUSALS = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC, errno.EDQUOT}


def _cannot_write(exc: OSError, out_root: str | None = None) -> str:
    """The one line of a refused write: where (the file, else the command's out_root), why, and the fix."""
    where = f" {exc.filename}" if exc.filename else f" under out_root={out_root}" if out_root else ""
    fix = "free some space" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else "make it writable"
    return (f"cannot write{where}: {exc.strerror}; {fix} or give a writable out_root=<folder> (what was "
            "half-written is not kept)")


_NO_RUN_FLAGS = ("--cfg", "-c", "--info", "-i", "-sc", "--shell-completion", "--hydra-help", "-p", "--package")


def _plan(args: list[str]) -> int:
    from hydra.errors import HydraException
    from omegaconf.errors import OmegaConfBaseException

    from srlcli.errors import SrlError
    from srlcli.plan import print_plan

    try:
        print_plan(args)
    except (SrlError, HydraException, OmegaConfBaseException) as exc:
        _err(f"srl sweep: error: {_one_line(exc) if not isinstance(exc, SrlError) else exc}")
        return EXIT_BAD_INPUT
    return EXIT_OK


def _held_multirun(name: str, args: Sequence[str]):
    """For `srl sweep -m` that runs jobs: the multirun's hold on its folder (refusing a second multirun into it,
    numbering the jobs after the earlier ones), yielding it; otherwise None."""
    from contextlib import nullcontext

    if name != "sweep" or not {"-m", "--multirun"} & set(args) or set(_NO_RUN_FLAGS) & set(args):
        return nullcontext(None)
    from srlcli.multirun import multirun

    return multirun(list(args))


# Groups a command takes beyond its defaults list: the sweep's experiments (+experiment=) and launchers.
_EXTRA_GROUPS = {"sweep": ("+experiment", "hydra/launcher")}


def command_help(name: str, args: Sequence[str]) -> str:
    """`srl <command> --help`: the command's own header, the config groups it composes (each with its options,
    the chosen one marked) and its composed config with ``args`` applied. Raises Hydra's errors for bad args."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from srlcli.paths import conf_dir
    from srlcli.schema import register_schemas

    command = COMMANDS[name]
    register_schemas()
    if name == "sweep" and "plan=true" in args:  # the matrix listed and costed, nothing run
        return _plan(list(args))
    overrides = [a for a in args if a not in ("--help", "-h", "-m", "--multirun")]
    with initialize_config_dir(config_dir=str(conf_dir()), version_base=None):
        cfg = compose(config_name=command.config, overrides=overrides, return_hydra_config=True)
    # Hydra's own settings are not the command's, nor the groups a choice picks for itself (size/<command>,
    # state_needs: chosen by ${size} and ${state})
    choices = {g: v for g, v in cfg.hydra.runtime.choices.items()
               if g != "hydra" and not g.startswith("hydra/") and "@" not in g and g != "state_needs"}
    groups = [*reversed(choices), *_EXTRA_GROUPS.get(name, ())]  # Hydra lists them last-composed first
    lines = [str(cfg.hydra.help.header).rstrip(), "", "== Configuration groups ==",
             "One option per group (group=option); * marks the one chosen." if groups else "(none)", ""]
    for group in groups:
        folder = conf_dir() / group.lstrip("+")
        options = sorted(p.stem for p in folder.glob("*.yaml") if not p.stem.endswith("_schema"))
        chosen = choices.get(group, "")
        if group == "hydra/launcher":
            options, chosen = sorted({*options, "basic", "joblib", "submitit_local", "submitit_slurm"}), "basic"
        lines.append(f"{group}: " + ", ".join(f"{o}*" if o == chosen else o for o in options))
    OmegaConf.set_struct(cfg, False)
    cfg.pop("hydra")
    lines += ["", "== Config ==", "Any key: key=value; a new one: +key=value; the composed config without running: "
              "--cfg job.", "", OmegaConf.to_yaml(cfg, resolve=False).rstrip(), "",
              "Hydra's own flags (-m, --cfg, -sc, --multirun ...): --hydra-help"]
    return "\n".join(lines)


def _complete(args: list[str]) -> int:
    """Answers a shell-completion query from Hydra's bash script, which runs `srl -sc query=bash`."""
    line = os.environ["COMP_LINE"]
    words = line.split()
    if len(words) >= 2 and words[1] in COMMANDS and (len(words) > 2 or line.endswith(" ")):
        # Hydra completes overrides after the app name: hide the command word from it.
        os.environ["COMP_LINE"] = " ".join(["srl", *words[2:]]) + (" " if line.endswith(" ") else "")
        return run_command(words[1], args)
    partial = words[1] if len(words) >= 2 else ""
    print(" ".join(name for name in COMMANDS if name.startswith(partial)))
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(usage())
        return EXIT_OK
    if args[0] in ("-V", "--version"):
        from srlcli import __version__

        print(f"srl {__version__}")
        return EXIT_OK
    if args[0] == "-sc" and "COMP_LINE" in os.environ:
        return _complete(args)
    name = args[0]
    if name not in COMMANDS:
        _err(f"srl: unknown command '{name}'\n\n{usage()}")
        return EXIT_BAD_INPUT
    if "--help" in args[1:] or "-h" in args[1:]:
        from hydra.errors import HydraException
        from omegaconf.errors import OmegaConfBaseException

        try:
            text = command_help(name, args[1:])
        except (HydraException, OmegaConfBaseException):  # a bad override: the command's run says it in one line
            return run_command(name, args[1:])
        try:
            print(text)
        except BrokenPipeError:  # `srl <command> --help | head`: the reader has what it wanted
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    return run_command(name, args[1:])


if __name__ == "__main__":
    sys.exit(main())

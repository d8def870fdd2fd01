"""`exo-opt VERB`'s start (issue 24, `study all`'s start-up): main builds the parser of the verb it was given only (the
other commands' subparsers named and described, their modules not imported); what it parses is what the whole parser
parses, and a mistyped verb or option is still answered from every command's parser."""

import subprocess
import sys

import pytest

from exo_opt.cli import all_commands, build_parser, main


def test_the_study_parser_imports_no_other_command_module():
    code = ("import sys; from exo_opt.cli import build_parser; build_parser('study')\n"
            "print(sorted(m for m in sys.modules if m.startswith('exo_opt.commands.') and m != 'exo_opt.commands.common'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.split() == ["['exo_opt.commands.study']"], out.stderr


@pytest.mark.parametrize("argv", [
    ["study", "all"], ["study", "cramer,bones", "--jobs", "2", "--out", "x", "--json"],
    ["size", "glowinski9", "--samples", "51", "--top", "3"], ["catalog", "list", "--kind", "motor"],
    ["models"],
])
def test_one_verbs_parser_parses_as_the_whole_parser(argv):
    def parsed(parser):  # a subparser object (e.g. `_parser`) by its prog: each build makes new ones
        return {k: getattr(v, "prog", v) for k, v in vars(parser.parse_args(argv)).items()}

    assert parsed(build_parser(argv[0])) == parsed(build_parser())


def test_every_verb_is_listed_and_a_mistyped_one_or_option_gets_did_you_mean(capsys):
    p = build_parser("study")
    names = next(a for a in p._actions if a.dest == "command").choices
    assert list(names) == list(all_commands())
    for argv, hint in ((["stdy", "all"], "did you mean study?"), (["study", "all", "--jbos", "2"], "did you mean --jobs?"),
                       (["size", "glowinski9", "--sampls", "5"], "did you mean --samples?")):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2 and hint in capsys.readouterr().err, argv

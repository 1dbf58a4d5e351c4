"""The README shows what the program prints: its example outputs are run and compared
(tests/readme_examples.py, which also writes them again), and the limits it states are the code's."""

import importlib.util
import math
from pathlib import Path

import pytest
import readme_examples

EXAMPLES = readme_examples.examples()
README = Path(readme_examples.README).read_text()


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    readme_examples.run(EXAMPLES, readme_examples.fresh_folder(tmp_path_factory.mktemp("readme")))
    return EXAMPLES


@pytest.mark.parametrize("index", range(len(EXAMPLES)), ids=[example.name[:90] for example in EXAMPLES])
def test_the_readme_shows_what_the_program_prints(ran, index):
    example = ran[index]
    if "dem" in "".join(example.commands) and importlib.util.find_spec("rasterio") is None:
        pytest.skip("a dem example needs the gis extra")
    differences = example.differences()
    assert not differences, (
        f"{example.name}\n  " + "\n  ".join(differences)
        + "\nre-measure with `python tests/readme_examples.py --update` and read the diff of README.md"
    )  # fmt: skip


def test_every_plain_block_of_the_readme_is_an_example_output_that_is_checked():
    """A block of output must say how it is made ($ lines, or after a python block); others name a language."""
    assert readme_examples.unchecked() == []
    assert len(EXAMPLES) >= 13


def test_the_checker_names_the_block_the_line_and_the_numbers_that_differ():
    text = "Intro\n\n```\n$ echo 'v_foot 23.8553 9487'\nv_foot 23.8553 9487\n```\n"
    (example,) = readme_examples.examples(text)
    example.printed = [["v_foot 23.8206 9502"]]
    assert example.name == "README.md:4 echo 'v_foot 23.8553 9487'"
    assert example.differences() == ["README.md:5: numbers 23.8553 → 23.8206, 9487 → 9502  (in: 'v_foot 23.8553 9487')"]


def test_the_readme_states_the_limits_the_code_sets():
    from runout.physics.profile_motion import BOUNCE_SPEED, MAX_BOUNCES, MAX_REVERSALS, V_NOTCH_CLIMB
    from runout.physics.survey import DENSE_POINTS, LEVEL_SLOPE, WIGGLE, WIGGLE_REACH

    words = " ".join(README.split())
    assert f"after {MAX_BOUNCES} of them from one take-off" in words
    assert f"{MAX_BOUNCES} flights in a row" in words
    assert f"climb less than {V_NOTCH_CLIMB * 100:g} cm" in words
    assert f"fewer than {DENSE_POINTS} points" in words
    assert f"on planes, {math.degrees(LEVEL_SLOPE):g}°" in words
    assert f"falls {WIGGLE:g} m below it, within {WIGGLE_REACH:g} m," in words
    assert f"slower than {BOUNCE_SPEED:g} m/s is no bounce" in words
    assert f"`oscillating` after {MAX_REVERSALS} reversals" in words

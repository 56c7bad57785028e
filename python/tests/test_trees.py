"""Trees in every format, node libraries, and errors that name what is wrong and where."""

import pytest

import betr
from conftest import SOLUTIONS, solution_text


def test_every_format_reads_back_as_the_same_tree():
    text = solution_text("cubes_and_bowl")
    tree = betr.Tree.parse(text)
    assert tree.size == 43 and tree.depth >= 5
    cases = [
        ("xml", tree.to_xml()),
        ("json", tree.to_json()),
        ("string", tree.to_string_form()),
    ]
    for fmt, out in cases:
        assert betr.Tree.parse(out, format=fmt) == tree, fmt
    assert str(tree) == tree.to_string_form()
    assert tree.to_xml().startswith("<?xml") and 'BTCPP_format="4"' in tree.to_xml()
    assert tree.to_svg().lstrip().startswith("<svg")
    assert betr.Tree.load(str(SOLUTIONS / "cubes_and_bowl.bt")) == tree
    assert tree != betr.Tree.parse(solution_text("trashpicking")) and tree != "s( )"


@pytest.mark.parametrize(
    "text, fmt, says, line, column",
    [
        ('s( "red cube" in "bowl"? ', "string", "", 1, None),
        ('s( fly to "bowl"! )', "string", "fly", 1, None),
        ("<root><BehaviorTree>", "xml", "", 1, None),
        ('{"root": 3}', "json", "", None, None),
    ],
)
def test_bad_trees_raise_tree_error_naming_the_place(text, fmt, says, line, column):
    with pytest.raises(betr.TreeError) as e:
        betr.Tree.parse(text, format=fmt)
    message = str(e.value)
    assert says in message
    if line is not None:
        assert e.value.line == line, message
        assert e.value.column is not None and e.value.column >= 1
        assert f":{e.value.line}:{e.value.column}:" in message
    assert isinstance(e.value, betr.BetrError)


def test_a_node_out_of_bounds_names_the_node_and_value():
    bad = 's( move to "bowl" (9.5, 0.0) 0.0! )'
    with pytest.raises(betr.TreeError) as e:
        betr.Tree.parse(bad)
    assert "9.5" in str(e.value)


def test_an_unknown_format_is_a_value_error():
    with pytest.raises(ValueError, match='"yaml"'):
        betr.Tree.parse("s( )", format="yaml")


def test_the_library_lists_its_behaviours():
    lib = betr.Library.study()
    assert "grasp" in lib and "fly" not in lib
    assert len(lib) == len(lib.behaviors) > 5
    tree = betr.Tree.parse(solution_text("tableware"), library=lib)
    assert tree.library.behaviors == lib.behaviors


def test_help_and_reprs_are_useful():
    assert "physics" in betr.Task.__doc__
    assert "xml" in betr.Tree.parse.__doc__ and "TreeError" in betr.Tree.parse.__doc__
    tree = betr.Tree.parse(solution_text("cubes_and_bowl"))
    assert repr(tree).startswith("Tree(43 nodes: s( f(")


def test_the_package_docstring_example_runs():
    import doctest

    failed, tried = doctest.testmod(betr)
    assert tried > 0 and failed == 0

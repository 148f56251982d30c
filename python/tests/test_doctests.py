"""The examples in the package's docstrings run and give what they show."""

import doctest

import noncoax


def test_the_docstring_examples():
    result = doctest.testmod(noncoax)
    assert result.attempted > 0
    assert result.failed == 0

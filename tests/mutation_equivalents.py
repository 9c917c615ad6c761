"""The surviving mutants of `make mutation` that are equivalent: no input tells them from
the original. Each is (module, function, the mutated line as mutmut writes it, stripped,
the reason); tests/mutation.py matches survivors by the first three."""

EQUIVALENTS = (
)

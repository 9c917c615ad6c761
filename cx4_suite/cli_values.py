"""The values of the command line's KEY=VALUE options (`--set`, `--grid`).

A value parses as a Python literal (numbers, tuples, strings in quotes);
anything that is not a literal is taken as the string itself (`--set
controller=agent`). A literal may hold calls of composers with literal
arguments, as a scene is written:

    --set "scene=[set_object_mass(0.05), set_joint_damping(2.0, joints=('joint_j5',))]"

A call is always a composer's, or a distribution's as a composer's value
(`set_object_mass(Uniform(0.02, 0.5))`): an unknown one, or one whose arguments
are not literals, is refused naming it. A `--grid` lists values at its top-level
commas.
"""

import ast
import dataclasses

from cx4_suite import composers
from cx4_suite import errors

BRACKETS = {'(': ')', '[': ']', '{': '}'}
QUOTES = ('"', "'")


def assignments(texts, option):
  """Returns {key: value} of KEY=VALUE texts, values parsed as literals."""
  return {key: parse_value(text, f'{option} {key}') for key, text in _pairs(texts, option)}


def grid(texts):
  """Returns {key: [value, ...]} of `--grid` KEY=V1,V2,... texts."""
  return {key: [parse_value(item, f'--grid {key}') for item in split_top_level(text)]
          for key, text in _pairs(texts, '--grid')}


def _pairs(texts, option):
  """Returns (key, value text) of KEY=VALUE texts, rejecting a key given twice."""
  found = {}
  for text in texts:
    key, equals, value = text.partition('=')
    key = key.strip()
    if not equals or not key.isidentifier():
      raise errors.InvalidParameterError(f'{option} expects KEY=VALUE, got {text!r}')
    if key in found:
      raise errors.InvalidParameterError(f'{option} gives {key!r} more than once')
    found[key] = value
  return list(found.items())


def split_top_level(text):
  """Splits `text` at the commas outside brackets and quotes: '(1,2),3' -> ['(1,2)', '3']."""
  items, current, closers, quote = [], [], [], None
  for char in text:
    if quote:
      quote = None if char == quote else quote
    elif char in QUOTES:
      quote = char
    elif char in BRACKETS:
      closers.append(BRACKETS[char])
    elif closers and char == closers[-1]:
      closers.pop()
    elif char == ',' and not closers:
      items.append(''.join(current))
      current = []
      continue
    current.append(char)
  items.append(''.join(current))
  return items


def parse_value(text, where):
  """Returns `text` as a Python literal, or as the string itself if it is not one.

  Literals may hold composer calls with literal arguments; `where` names the
  option in errors.

  Raises:
    InvalidParameterError: for an empty value, or a composer call whose arguments are
      not literals (unpacked with * or **, names) or do not fit the composer.
    UnknownNameError: for a call of a name that is not a composer's.
  """
  text = text.strip()
  if not text:
    raise errors.InvalidParameterError(f'{where}: empty value')
  try:
    tree = ast.parse(text, mode='eval').body
  except (SyntaxError, ValueError, MemoryError, RecursionError):
    return text
  try:
    return _literal(tree, where)
  except _NotALiteral:
    return text


def _composer_call(node, where):
  """Returns the composer (or distribution) that the call `node` makes; a call of anything
  but such a name (np.array(...)) is no literal."""
  if not isinstance(node.func, ast.Name):
    raise _NotALiteral()
  name = node.func.id
  try:
    factory = composers.call_factory(name)
  except errors.UnknownNameError as unknown:
    raise errors.UnknownNameError(f'{where}: {unknown}') from None
  if any(isinstance(argument, ast.Starred) for argument in node.args) or any(
      keyword.arg is None for keyword in node.keywords):
    raise errors.InvalidParameterError(
        f'{where}: {name}(...) must list its arguments, not unpack them with * or **,'
        f' got {ast.unparse(node)}')
  try:
    args = [_literal(argument, where) for argument in node.args]
    kwargs = {keyword.arg: _literal(keyword.value, where) for keyword in node.keywords}
  except _NotALiteral:
    raise errors.InvalidParameterError(
        f'{where}: the arguments of {name}(...) must be literals (numbers, strings, lists,'
        f' tuples, composer calls), got {ast.unparse(node)}') from None
  try:
    return factory(*args, **kwargs)
  except errors.Cx4Error:
    raise
  except TypeError as mismatch:  # arguments that do not fit the composer's signature
    fields = ', '.join(field.name for field in dataclasses.fields(factory))
    raise errors.InvalidParameterError(
        f'{where}: composer {name!r}: {mismatch}; its arguments: {fields}') from None


class _NotALiteral(Exception):
  """An expression that is neither a literal nor a composer call."""


def _literal(node, where):
  """Returns the value of a literal expression in which composer calls may appear."""
  if isinstance(node, ast.Call):
    return _composer_call(node, where)
  if isinstance(node, (ast.List, ast.Tuple)):
    values = [_literal(element, where) for element in node.elts]
    return values if isinstance(node, ast.List) else tuple(values)
  if isinstance(node, ast.Dict):
    return {_literal(key, where): _literal(value, where)
            for key, value in zip(node.keys, node.values)}
  try:
    return ast.literal_eval(node)
  except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
    raise _NotALiteral() from None

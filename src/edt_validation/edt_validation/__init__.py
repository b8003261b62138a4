"""Input validation of the EDT simulator, without ROS and without the other edt packages.

- :mod:`edt_validation.validators`: small named validators ("must be a finite number > 0") and
  the one-line message style "WHERE: WHAT = VALUE: ALLOWED".
- :mod:`edt_validation.typed`: the strict typing of YAML values (scenarios, law parameters,
  sweep files).

Every edt package may import it; it imports only the standard library.
"""

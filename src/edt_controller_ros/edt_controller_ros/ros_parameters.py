"""A law's parameters as ROS parameters of its controller node (``-p name:=value``).

:func:`declare_law_parameters` declares each keyword argument of a law class
(:func:`~edt_controller_ros.parameters.law_parameters`) on an rclpy node, statically typed from
its default, with a description, units and bound (``ros2 param describe`` shows them), read
only (the law reads them once, when it is built), and returns the values as keyword arguments.
:func:`law_for_node` is what a controller node calls with what it was given to run: a law
object, a law class, or None (the class named by the node's ``law`` parameter).

Overrides follow the rules of :func:`~edt_controller_ros.parameters.check_value`, which rclpy's
static typing does not (it rejects ``-p dwell_s:=20`` for a float): each parameter is first
declared dynamically typed to read what was given, checked, then declared again, statically
typed, with the checked value.
"""

import inspect
import math

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.parameter import Parameter

from edt_controller_ros.errors import LawError
from edt_controller_ros.parameters import LawParameter, check_value, law_parameters
from edt_controller_ros.plugins import FILE_SPEC_FORM, instantiate, law_class

#: the generic controller's parameter naming its law (a controller spec)
LAW_PARAMETER = LawParameter(
    "law", str, "", f"The control law: a registered name (./edt controllers) or {FILE_SPEC_FORM}.")
_ROS_TYPES = {bool: Parameter.Type.BOOL, int: Parameter.Type.INTEGER,
              float: Parameter.Type.DOUBLE, str: Parameter.Type.STRING}
_INT64 = 2 ** 63 - 1


def descriptor(param):
    """The read-only ParameterDescriptor of ``param``: description, units and bound.

    An inclusive bound (>=, <=) becomes the descriptor's range as well.
    """
    constraints = [text for text in (f"units: {param.units}" if param.units else "",
                                     param.constraint(),
                                     "unset by default (the law's own fallback)"
                                     if param.default is None else "") if text]
    out = ParameterDescriptor(description=param.description,
                              additional_constraints="; ".join(constraints), read_only=True)
    if param.bound is not None and param.bound[0] in (">=", "<="):
        low, high = ((param.bound[1], math.inf) if param.bound[0] == ">="
                     else (-math.inf, param.bound[1]))
        if param.type is float:
            out.floating_point_range = [FloatingPointRange(from_value=low, to_value=high)]
        elif param.type is int:
            out.integer_range = [IntegerRange(
                from_value=-_INT64 if low == -math.inf else math.ceil(low),
                to_value=_INT64 if high == math.inf else math.floor(high))]
    return out


def declare_typed(node, param, law_name=""):
    """Declare ``param`` on ``node`` and return its value (the override, checked, or the default).

    ``law_name`` (the law class's name) goes into the error messages.

    Raises
    ------
    LawError
        The node already has a parameter of that name, or the override is of the wrong type or
        outside the bound (the message names the node, the parameter, what it takes, the value).
    """
    if node.has_parameter(param.name):
        raise LawError(f"node {node.get_name()}: the law's parameter {param.name!r} is a name the "
                       "node already uses; rename that keyword argument")
    given = node.declare_parameter(param.name, param.default,
                                   ParameterDescriptor(dynamic_typing=True)).value
    where = f"node {node.get_name()}" + (f" ({law_name})" if law_name else "")
    value = check_value(param, given, where)
    node.undeclare_parameter(param.name)
    node.declare_parameter(param.name, _ROS_TYPES[param.type] if value is None else value,
                           descriptor(param), ignore_override=True)
    return value


def declare_law_parameters(node, cls):
    """Declare the parameters of law class ``cls`` on ``node``; their values as keyword arguments.

    Parameters
    ----------
    node : rclpy.node.Node
    cls : type
        A law class (its ``__init__`` keyword arguments are the parameters).

    Returns
    -------
    dict
        name -> value (the override, or the default; None for an unset one).

    Raises
    ------
    LawError
        As :func:`declare_typed`, or the class's arguments cannot be parameters.
    """
    return {p.name: declare_typed(node, p, cls.__name__) for p in law_parameters(cls)}


def law_for_node(node, law=None):
    """The law object a controller node runs.

    Parameters
    ----------
    node : rclpy.node.Node
    law : object, type or None
        A law object (returned as it is); a law class (built with the parameters
        :func:`declare_law_parameters` reads from the node); None: the class named by the node's
        ``law`` parameter (:data:`LAW_PARAMETER`, a controller spec), built likewise.

    Raises
    ------
    LawError
        No ``law`` parameter (None given), a bad spec, a bad parameter, or the law rejected its
        parameters.
    """
    if law is None:
        spec = declare_typed(node, LAW_PARAMETER)
        if not spec:
            raise LawError(f"node {node.get_name()}: no law given; set -p law:=NAME "
                           f"(./edt controllers lists them) or -p law:={FILE_SPEC_FORM}")
        law = law_class(spec)
    if inspect.isclass(law):
        return instantiate(law, declare_law_parameters(node, law), f"node {node.get_name()}")
    return law

"""``--foxglove [HOST:]PORT``: where the live Foxglove view listens, checked before a run starts.

Bare ``--foxglove`` is ``127.0.0.1:8765`` (the Foxglove app's default connection). HOST is a
loopback address only (``127.0.0.1`` or another of 127.0.0.0/8, ``::1`` written ``[::1]``, or
``localhost``): the view has no authentication, so it is never offered to a network. No name is
looked up (``localhost`` is taken as 127.0.0.1). PORT is 1-65535, or 0 for a free port the OS
picks. A port already in use is refused here, before anything runs, rather than by the server
after the run has started.
"""

import errno
import ipaddress
import socket
from typing import NamedTuple

from edt_sim_ros.core.errors import InputError

OPTION = "--foxglove"
DEFAULT_ENDPOINT = "127.0.0.1:8765"  # the same as edt_sim_ros.nodes.foxglove_view's defaults
LOCALHOST = "localhost"
_ALLOWED = ("HOST is 127.0.0.1 (or another 127.x.y.z), [::1] or localhost; PORT is 1-65535, "
            "or 0 for a free one")


class Endpoint(NamedTuple):
    """Where the view listens: a loopback address (no brackets) and a port (0: any free)."""

    host: str
    port: int


def add_foxglove_option(parser):
    """Add ``--foxglove [HOST:]PORT`` to an argparse ``parser`` (checked by
    :func:`foxglove_endpoint` when the verb runs, so a bad one is one line and exit 2)."""
    parser.add_argument(
        OPTION, nargs="?", const=DEFAULT_ENDPOINT, default=None, metavar="[HOST:]PORT",
        help="serve the run live to the Foxglove app over WebSocket (bare: "
             f"{DEFAULT_ENDPOINT}; loopback addresses only); see docs/foxglove.md")


def split_endpoint(text):
    """``[HOST:]PORT`` -> ``Endpoint`` (host default 127.0.0.1), the syntax only.

    Raises
    ------
    InputError
        If it is not of that form, or the port is not a whole number in [0, 65535].
    """
    text = str(text).strip()
    if text.startswith("["):  # [v6]:PORT
        host, sep, port = text[1:].partition("]:")
        if not sep:
            raise InputError(f"{OPTION} {text!r}: an IPv6 host is written [ADDRESS]:PORT "
                             f"(e.g. [::1]:8765); {_ALLOWED}")
    elif text.count(":") == 1:
        host, _, port = text.partition(":")
    elif ":" in text:
        raise InputError(f"{OPTION} {text!r}: write an IPv6 host in brackets, [::1]:8765; "
                         f"{_ALLOWED}")
    else:
        host, port = "127.0.0.1", text
    if not port.isdigit() or not 0 <= int(port) <= 65535:
        raise InputError(f"{OPTION} {text!r}: port {port!r} is not a whole number in [0, 65535]; "
                         f"{_ALLOWED}")
    return Endpoint(host or "127.0.0.1", int(port))


def check_loopback(host, text=None):
    """The address to listen on if ``host`` is a loopback one (``localhost`` -> 127.0.0.1).

    Raises
    ------
    InputError
        If ``host`` is another name or address (never looked up: only literal addresses).
    """
    if host.lower() == LOCALHOST:
        return "127.0.0.1"
    try:
        address = ipaddress.ip_address(host)
    except ValueError:
        address = None
    if address is None or not address.is_loopback:
        raise InputError(f"{OPTION} {text or host!r}: host {host!r} is not local; the view serves "
                         f"this machine only: {_ALLOWED}")
    return str(address)


def check_port_free(host, port, text=None):
    """Raise :class:`InputError` if nothing can listen on ``host:port`` (in use, say).

    Binds and closes a socket with SO_REUSEADDR, as the SDK's server binds (a port in
    TIME_WAIT is free to it). Port 0 is always free.
    """
    if port == 0:
        return
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError as error:
            why = "is in use" if error.errno == errno.EADDRINUSE else \
                f"cannot be bound ({error.strerror})"
            raise InputError(f"{OPTION} {text or f'{host}:{port}'!r}: port {port} on {host} {why}; "
                             "choose another port, or 0 for a free one") from None


def endpoint_text(endpoint):
    """``HOST:PORT`` (``[v6]:PORT``) of an :class:`Endpoint`, as :func:`split_endpoint` reads
    it; "" for None."""
    if endpoint is None:
        return ""
    host = f"[{endpoint.host}]" if ":" in endpoint.host else endpoint.host
    return f"{host}:{endpoint.port}"


def foxglove_endpoint(text):
    """The checked ``Endpoint`` of a ``--foxglove`` value, or None if the option was not given.

    Call it first thing in a verb's ``run``: a bad value is an :class:`InputError` (one line,
    exit 2) before anything starts.

    Raises
    ------
    InputError
        Malformed, a host that is not a loopback address, or a port that is in use.
    """
    if text is None:
        return None
    host, port = split_endpoint(text)
    host = check_loopback(host, text)
    check_port_free(host, port, text)
    return Endpoint(host, port)

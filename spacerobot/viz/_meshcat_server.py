"""meshcat's ZMQ/web-socket server, bound to 127.0.0.1 only (run as a child process).

meshcat 0.3's ``meshcat.servers.zmqserver`` binds its ZMQ socket to the host it is given
but starts its web server with tornado's ``listen(port)``, which listens on every
interface. This wrapper passes ``address="127.0.0.1"`` to the web server and a loopback
``zmq_url`` to the ZMQ socket, prints ``zmq_url=...`` and ``web_url=...`` like meshcat's
server, and exits on SIGTERM, SIGINT, or when its parent process (``--parent PID``) is gone,
so that no server outlives the viewer that started it. It serves only requests whose
``Host`` is ``127.0.0.1:PORT`` or ``localhost:PORT`` (and whose ``Origin``, if any, is
``http://`` one of those): a web page of another site cannot reach it by a name that
resolves to 127.0.0.1 (DNS rebinding).

Usage: ``python -m spacerobot.viz._meshcat_server [--parent PID]``.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from typing import Any

HOST = "127.0.0.1"


def allowed_hosts(port: int) -> tuple[str, ...]:
    """The ``Host`` headers the server answers: this machine's loopback names, its port."""
    return (f"{HOST}:{port}", f"localhost:{port}")


def refusal(headers: Any, port: int) -> str | None:
    """Why a request with these headers is refused, or ``None`` if it is served.

    ``Host`` must name the loopback address with the server's port (a page of another
    site whose name resolves to 127.0.0.1 sends its own name: DNS rebinding), and an
    ``Origin``, when sent, must be ``http://`` one of those.
    """
    hosts = allowed_hosts(port)
    host = headers.get("Host", "")
    if host not in hosts:
        return f"Host {host!r} is not {' or '.join(hosts)}"
    origin = headers.get("Origin")
    if origin is not None and origin not in tuple(f"http://{h}" for h in hosts):
        return f"Origin {origin!r} is not http://{' or http://'.join(hosts)}"
    return None


def _bridge_class() -> Any:
    import tornado.web
    from meshcat.servers import zmqserver
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    bound: list[int] = []  # the port the web server listens on, once it does

    def guarded(handler: type) -> type:
        class Guarded(handler):  # type: ignore[misc, valid-type]
            """meshcat's handler that refuses requests not addressed to the loopback."""

            def prepare(self) -> Any:
                why = refusal(self.request.headers, bound[-1])
                if why is not None:
                    raise tornado.web.HTTPError(403, why)
                return super().prepare()

            def check_origin(self, origin: str) -> bool:
                return refusal(self.request.headers, bound[-1]) is None

        Guarded.__name__ = f"Loopback{handler.__name__}"
        return Guarded

    class LoopbackBridge(ZMQWebSocketBridge):  # type: ignore[misc]
        """meshcat's bridge, listening on 127.0.0.1, serving requests addressed to it only.

        Its handlers check ``Host`` and ``Origin`` (:func:`refusal`).
        """

        def make_app(self) -> Any:
            app = tornado.web.Application([  # meshcat's routes, guarded
                (r"/static/(.*)", guarded(zmqserver.StaticFileHandlerNoCache),
                 {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML}),
                (r"/", guarded(zmqserver.WebSocketHandler), {"bridge": self}),
            ])
            listen = app.listen

            def listen_loopback(port: int, **kwargs: Any) -> Any:
                kwargs["address"] = HOST
                server = listen(port, **kwargs)
                bound.append(port)
                return server

            app.listen = listen_loopback
            return app

    return LoopbackBridge


def main(argv: list[str] | None = None) -> int:
    """Run the server until SIGTERM/SIGINT or until the parent process exits."""
    parser = argparse.ArgumentParser(prog="python -m spacerobot.viz._meshcat_server")
    parser.add_argument("--parent", type=int, default=None,
                        help="exit when the process with this id is gone")
    args = parser.parse_args(argv)
    bridge = _bridge_class()(host=HOST)  # zmq_url None -> tcp://127.0.0.1:<free port>
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url={bridge.web_url}")
    sys.stdout.flush()

    def stop(*_: object) -> None:
        bridge.ioloop.add_callback_from_signal(bridge.ioloop.stop)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    if args.parent is not None:
        import tornado.ioloop

        def watch() -> None:
            if os.getppid() != args.parent:  # re-parented: the viewer died without stopping us
                bridge.ioloop.stop()

        tornado.ioloop.PeriodicCallback(watch, 250).start()
    bridge.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())

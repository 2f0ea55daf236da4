"""meshcat's ZMQ/web-socket server, bound to 127.0.0.1 only (run as a child process).

meshcat 0.3's ``meshcat.servers.zmqserver`` binds its ZMQ socket to the host it is given
but starts its web server with tornado's ``listen(port)``, which listens on every
interface. This wrapper passes ``address="127.0.0.1"`` to the web server and a loopback
``zmq_url`` to the ZMQ socket, prints ``zmq_url=...`` and ``web_url=...`` like meshcat's
server, and exits on SIGTERM, SIGINT, or when its parent process (``--parent PID``) is gone,
so that no server outlives the viewer that started it.

Usage: ``python -m spacerobot.viz._meshcat_server [--parent PID]``.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from typing import Any

HOST = "127.0.0.1"


def _bridge_class() -> Any:
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LoopbackBridge(ZMQWebSocketBridge):  # type: ignore[misc]
        """meshcat's bridge whose web server listens on 127.0.0.1 only."""

        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen

            def listen_loopback(port: int, **kwargs: Any) -> Any:
                kwargs["address"] = HOST
                return listen(port, **kwargs)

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

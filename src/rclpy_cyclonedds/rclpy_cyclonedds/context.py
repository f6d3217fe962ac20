"""rclpy.context.Context, init/shutdown and rclpy's signal handling for the embedded runtime."""

import os
import signal
import sys
import threading
import weakref

from .arguments import parse_ros_args
from .exceptions import RCLError

_contexts = weakref.WeakSet()  # every initialized context (the signal handler shuts them down)


class Context:
    """
    rclpy.context.Context.

    ``init(args=None, *, initialize_logging=True, domain_id=None)``, ``ok()``, ``shutdown()``,
    ``try_shutdown()``, ``on_shutdown(cb)``, ``get_domain_id()``.
    """

    def __init__(self):
        self._lock = threading.RLock()
        self._initialized = False
        self._shut = False
        self._callbacks = []
        self._domain_id = None
        self._participant = None
        self.ros_arguments = None
        self.non_ros_args = []

    def init(self, args=None, *, initialize_logging=True, domain_id=None):
        with self._lock:
            if self._initialized:
                raise RuntimeError('Context.init() must only be called once')
            argv = list(sys.argv if args is None else args)
            self.ros_arguments, self.non_ros_args = parse_ros_args(
                argv[1:] if args is None else argv
            )
            if domain_id is None:
                env = os.environ.get('ROS_DOMAIN_ID', '').strip()
                try:
                    domain_id = int(env) if env else 0
                except ValueError:
                    raise RCLError(f"ROS_DOMAIN_ID='{env}' is not an integer") from None
            if not 0 <= domain_id <= 232:
                raise RCLError(f'domain id {domain_id} out of range [0, 232]')
            self._domain_id = domain_id
            from .logging import set_logger_level

            for name, lvl in self.ros_arguments.log_levels:
                set_logger_level(name, lvl)
            self._initialized = True
            self._shut = False
            _contexts.add(self)

    @property
    def handle(self):
        return self

    def ok(self):
        return self._initialized and not self._shut

    def get_domain_id(self):
        if not self._initialized:
            raise RuntimeError('Context must be initialized before it can be used')
        return self._domain_id

    @property
    def participant(self):
        """Return the context's DDS participant, made on first use."""
        with self._lock:
            if not self.ok():
                raise RuntimeError('Context must be initialized before it can be used')
            if self._participant is None:
                from .dds import DdsParticipant

                self._participant = DdsParticipant(self._domain_id)
            return self._participant

    def on_shutdown(self, callback):
        if not callable(callback):
            raise TypeError('callback should be a callable, got {}'.format(type(callback)))
        with self._lock:
            if self._shut:
                callback()
            else:
                self._callbacks.append(callback)
        return callback

    def _remove_on_shutdown(self, callback):
        with self._lock:
            try:
                self._callbacks.remove(callback)
            except ValueError:
                pass

    def _do_shutdown(self):
        with self._lock:
            self._shut = True
            callbacks, self._callbacks = self._callbacks, []
        for cb in callbacks:
            try:
                cb()
            except Exception:
                pass
        with self._lock:
            p, self._participant = self._participant, None
        if p is not None:
            p.close()

    def shutdown(self):
        with self._lock:
            if not self.ok():
                raise RuntimeError('Context must be initialized before it can be shutdown')
        self._do_shutdown()

    def try_shutdown(self):
        with self._lock:
            if not self.ok():
                p, self._participant = self._participant, None
                if p is not None:  # shut down by a signal: release DDS now
                    p.close()
                return
        self._do_shutdown()

    def _shutdown_from_signal(self):
        # wake everything; DDS entities are closed when the owner calls shutdown/try_shutdown
        with self._lock:
            if not self.ok():
                return
            self._shut = True
            callbacks, self._callbacks = self._callbacks, []
        for cb in callbacks:
            try:
                cb()
            except Exception:
                pass


_default_context = None
_default_lock = threading.Lock()


def get_default_context(*, shutting_down=False):
    """
    rclpy.utilities.get_default_context.

    The default context, made on first use; with shutting_down=True it is handed out one last
    time and the next call makes a fresh one, so that ``init(); shutdown(); init()`` works as
    in rclpy.
    """
    global _default_context
    context = _default_context
    if context is not None and not shutting_down:
        # the common case without the lock (rclpy.ok() in a spin loop asks once per callback):
        # the global is set and cleared under the lock, and reading it is atomic
        return context
    with _default_lock:
        if _default_context is None:
            _default_context = Context()
        context = _default_context
        if shutting_down:
            _default_context = None
        return context


def try_shutdown_default():
    """
    rclpy.utilities.try_shutdown for the default context.

    Shut it down if it is running and replace it by a fresh one once it is down.
    """
    global _default_context
    with _default_lock:
        if _default_context is None:
            _default_context = Context()
        _default_context.try_shutdown()
        if not _default_context.ok():
            _default_context = None


# --- signal handling (rclpy.signals, SignalHandlerOptions.ALL) ------------------------------


class SignalHandlerOptions:
    NO = 0
    SIGINT = 1
    SIGTERM = 2
    ALL = 3


_old_handlers = {}


def _handler(signum, frame):
    for ctx in list(_contexts):
        ctx._shutdown_from_signal()
    old = _old_handlers.get(signum)
    if callable(old):
        old(signum, frame)


def install_signal_handlers(options=SignalHandlerOptions.ALL):
    if threading.current_thread() is not threading.main_thread():
        return
    wanted = []
    if options in (SignalHandlerOptions.ALL, SignalHandlerOptions.SIGINT):
        wanted.append(signal.SIGINT)
    if options in (SignalHandlerOptions.ALL, SignalHandlerOptions.SIGTERM):
        wanted.append(signal.SIGTERM)
    for s in wanted:
        if s in _old_handlers:
            continue
        _old_handlers[s] = signal.getsignal(s)
        signal.signal(s, _handler)


def uninstall_signal_handlers():
    if threading.current_thread() is not threading.main_thread():
        return
    for s, old in list(_old_handlers.items()):
        signal.signal(s, old if old is not None else signal.SIG_DFL)
        del _old_handlers[s]

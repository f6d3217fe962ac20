"""rclpy.task.Future (the subset the runtime uses)."""

import threading


class Future:
    def __init__(self, *, executor=None):
        self._state = 'PENDING'
        self._result = None
        self._exception = None
        self._callbacks = []
        self._lock = threading.Lock()
        self._executor = executor

    def cancel(self):
        with self._lock:
            if self._state != 'PENDING':
                return
            self._state = 'CANCELLED'
        self._schedule_or_invoke_done_callbacks()

    def cancelled(self):
        return self._state == 'CANCELLED'

    def done(self):
        return self._state != 'PENDING'

    def result(self):
        if self._exception:
            raise self._exception
        return self._result

    def exception(self):
        return self._exception

    def set_result(self, result):
        with self._lock:
            self._result = result
            self._state = 'FINISHED'
        self._schedule_or_invoke_done_callbacks()

    def set_exception(self, exception):
        with self._lock:
            self._exception = exception
            self._state = 'FINISHED'
        self._schedule_or_invoke_done_callbacks()

    def _schedule_or_invoke_done_callbacks(self):
        callbacks, self._callbacks = self._callbacks, []
        for cb in callbacks:
            try:
                cb(self)
            except Exception as e:  # as rclpy: report, do not propagate
                import sys

                print(f'Unhandled exception in done callback: {e!r}', file=sys.stderr)
        ex = self._executor
        if ex is not None:
            ex.wake()

    def add_done_callback(self, callback):
        invoke = False
        with self._lock:
            if self._state != 'PENDING':
                invoke = True
            else:
                self._callbacks.append(callback)
        if invoke:
            callback(self)


class Task(Future):
    """A callable wrapped as a future (executor.create_task)."""

    def __init__(self, handler, args=None, kwargs=None, executor=None):
        super().__init__(executor=executor)
        self._handler, self._args, self._kwargs = handler, args or (), kwargs or {}

    def __call__(self):
        if self.done():
            return
        try:
            self.set_result(self._handler(*self._args, **self._kwargs))
        except Exception as e:
            self.set_exception(e)

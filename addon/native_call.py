"""The native transfer on a worker thread, so that Blender's UI keeps running while the
core computes (the modal operator polls its progress and can cancel it)."""

import threading


class NativeCall:
    """The native transfer on a worker thread: the call releases the GIL for its whole
    work, so Blender's modal timer keeps running, polls :attr:`fraction` and cancels
    through the native ``Progress``. The thread touches no Blender data (only the arrays
    read before it started)."""

    def __init__(self, nat, kwargs):
        self.progress = nat.Progress()
        self.result = None
        self.error = None
        self._thread = threading.Thread(
            target=self._work, args=(nat, kwargs), name="onbeat-transfer", daemon=True
        )
        self._thread.start()

    def _work(self, nat, kwargs):
        try:
            self.result = nat.transfer(**kwargs, progress=self.progress)
        except BaseException as exc:  # handed to the main thread in wait()
            self.error = exc

    @property
    def running(self):
        return self._thread.is_alive()

    def wait(self, timeout=None):
        self._thread.join(timeout)

    def cancel(self):
        """Stops the work at its next check and waits for the thread to end."""
        self.progress.cancel()
        self._thread.join()

"""
rclpy.service.Service and rclpy.client.Client for the embedded runtime.

rclpy.service.Service and rclpy.client.Client for the embedded runtime, on ROS 2's request/reply
mapping as rmw_cyclonedds_cpp (Jazzy) lays it out:

* DDS topics ``rq/<service>Request`` and ``rr/<service>Reply``, types
  ``pkg::srv::dds_::T_Request_`` / ``T_Response_`` (the embedded message classes
  ``pkg/srv/T_Request`` / ``T_Response``);
* every sample is the CDR encapsulation header, then rmw_cyclonedds_cpp's request header
  ``cdds_request_header_t {uint64 guid; int64 seq}`` (in the sample's byte order), then the request
  or response fields, aligned as if the header were not there (it is 16 bytes): ``guid`` is the
  instance handle of the client's request writer, ``seq`` the request's sequence number; the
  service echoes both, the client takes only replies carrying its own ``guid``;
* a client's two endpoints carry USER_DATA ``clientid=<id>;``, a service's ``serviceid=<id>;``
  (then ``typehash=RIHS01_...;`` of the request or response message, added by the graph hooks),
  ``<id>`` from the participant GUID prefix and a counter, written as csid_to_string() does;
* before replying, a service waits up to 100 ms (10 ms steps) until its reply writer has matched
  the reader carrying the request writer's ``clientid`` (rmw_send_response); a client's service is
  ready when a request reader and a reply writer with the same ``serviceid`` are matched
  (check_for_service_reader_writer), or, for peers without ids, when both are matched at all;
* the endpoints match inside the participant (no IgnoreLocal): a client and a service of one
  process talk through Cyclone DDS.
"""

import struct
import threading
import time

from .dds import ddspy_write
from .graph import _user_data as _user_data_of
from .graph import SERVICE_REPLY_PREFIX, SERVICE_REQUEST_PREFIX
from .task import Future

__all__ = ['Client', 'Service', 'csid_to_string', 'request_topic', 'reply_topic']

_HEADER = {
    1: struct.Struct('<Qq'),
    0: struct.Struct('>Qq'),
}  # by the encapsulation's byte-order flag
_HEADER_SIZE = 16
# rmw_send_response: wait for the client's reply reader at most this long, in these steps
_REPLY_READER_WAIT_S = 0.100
_REPLY_READER_STEP_S = 0.010
_sequence_lock = threading.Lock()
_sequence = 0  # rmw_send_request's process-wide counter


def request_topic(service_name):
    return f'{SERVICE_REQUEST_PREFIX}{service_name}Request'


def reply_topic(service_name):
    return f'{SERVICE_REPLY_PREFIX}{service_name}Reply'


def csid_to_string(csid: bytes) -> str:
    """
    rmw_cyclonedds_cpp's csid_to_string.

    Hex octets joined by '.', the first padded to 2 with a space.
    """
    return f'{csid[0]:2x}' + ''.join(f'.{b:x}' for b in csid[1:])


def _user_data(qos, key):
    return _user_data_of(qos or ()).get(key)


def pack(header, msg_type, msg):
    """CDR sample of ``msg`` with the request header ``(guid, seq)`` (little-endian)."""
    data = msg_type._cdr_encode(msg)
    return data[:4] + _HEADER[data[1] & 1].pack(*header) + data[4:]


def unpack(msg_type, data):
    """((guid, seq), message) of a request/reply sample."""
    header = _HEADER[data[1] & 1].unpack_from(data, 4)
    return header, msg_type._cdr_decode(data[:4] + data[4 + _HEADER_SIZE:])


class _Endpoints:
    """
    The reader/writer pair of a service or client, as the executor sees it.

    ``_ref``, ``_condition`` and ``_node`` like a Subscription's, ``_kind`` tells it how to
    dispatch.
    """

    def __init__(self, node, srv_type, srv_name, qos_profile, reader, condition, writer, resolved):
        self._node = node
        self.srv_type = srv_type
        self.srv_name = srv_name  # as given, as rclpy keeps it; service_name is the resolved one
        self._service_name = resolved
        self.qos_profile = qos_profile
        self._reader, self._ref, self._condition = reader, reader._ref, condition
        self._writer = writer
        self._local = ()

    @property
    def service_name(self):
        return self._service_name

    @property
    def topic(self):
        return self._service_name

    @property
    def handle(self):
        return self

    def destroy(self):
        r, w, c = self._reader, self._writer, self._condition
        self._reader = self._writer = self._condition = self._ref = None
        if r is not None:
            self._node._participant.delete('reader', r, self._node, condition=c)
            self._node._participant.delete('writer', w, self._node)


class Service(_Endpoints):
    """rclpy.service.Service: ``callback(request, response) -> response`` runs in the executor."""

    _kind = 'r'

    def __init__(
        self, node, srv_type, srv_name, callback, qos_profile, reader, condition, writer, resolved
    ):
        super().__init__(
            node, srv_type, srv_name, qos_profile, reader, condition, writer, resolved
        )
        self.callback = callback

    def _handle(self, sample):
        data, publication_handle = sample
        header, request = unpack(self.srv_type.Request, data)
        response = self.callback(request, self.srv_type.Response())
        self.send_response(response, (header, publication_handle))

    def send_response(self, response, header):
        if not isinstance(response, self.srv_type.Response):
            raise TypeError()
        (guid_seq, publication_handle) = header
        if self._writer is None or not self._client_present(publication_handle):
            return
        ret = ddspy_write(self._writer._ref, pack(guid_seq, self.srv_type.Response, response))
        if ret < 0:
            self._node.get_logger().error(
                f'failed to send response on {self._service_name} (DDS error {ret})'
            )

    def _client_present(self, publication_handle):
        """
        rmw_send_response's wait for the client's reply reader.

        False: the client is gone or did not show its reader in time (the reply is not
        sent, as rmw does).
        """
        end = time.monotonic() + _REPLY_READER_WAIT_S
        while True:
            try:
                request_writer = self._reader.get_matched_publication_data(publication_handle)
            except Exception:
                request_writer = None
            if request_writer is None:
                return False
            client_id = _user_data(request_writer.qos, 'clientid')
            if client_id is None or any(
                _user_data(
                    getattr(self._writer.get_matched_subscription_data(h), 'qos', None), 'clientid'
                )
                == client_id
                for h in self._writer.get_matched_subscriptions()
            ):
                return True
            if time.monotonic() >= end:
                self._node.get_logger().warning(
                    f"{self._service_name}: the client's reply reader did not match in "
                    f'{_REPLY_READER_WAIT_S:g} s, response not sent'
                )
                return False
            time.sleep(_REPLY_READER_STEP_S)


class Client(_Endpoints):
    """rclpy.client.Client: call_async() -> Future, call(), wait_for_service(), ...."""

    _kind = 'p'

    def __init__(self, node, srv_type, srv_name, qos_profile, reader, condition, writer, resolved):
        super().__init__(
            node, srv_type, srv_name, qos_profile, reader, condition, writer, resolved
        )
        self._guid = (
            writer.get_instance_handle() & 0xFFFF_FFFF_FFFF_FFFF
        )  # rmw: the request writer's instance handle (uint64)
        self._pending_requests = {}
        self._lock = threading.Lock()

    @property
    def context(self):
        return self._node.context

    def call_async(self, request):
        if not isinstance(request, self.srv_type.Request):
            raise TypeError()
        global _sequence
        with _sequence_lock:
            _sequence += 1
            seq = _sequence
        future = Future(executor=self._node.executor)
        with self._lock:
            self._pending_requests[seq] = future
        future.add_done_callback(self.remove_pending_request)
        if self._writer is None:
            raise RuntimeError('client was destroyed')
        ret = ddspy_write(
            self._writer._ref, pack((self._guid, seq), self.srv_type.Request, request)
        )
        if ret < 0:
            self.remove_pending_request(future)
            from cyclonedds.core import DDSException

            raise DDSException(ret, f'Occurred while sending a request on {self._service_name}')
        return future

    def call(self, request, timeout_sec=None):
        """
        Send a request and wait for its response; None on timeout.

        An executor must spin the node in another thread.
        """
        if not isinstance(request, self.srv_type.Request):
            raise TypeError()
        event = threading.Event()
        future = self.call_async(request)
        future.add_done_callback(lambda _f: event.set())
        if not future.done() and not event.wait(timeout_sec):
            self.remove_pending_request(future)
        if future.exception() is not None:
            raise future.exception()
        return future.result()

    def remove_pending_request(self, future):
        with self._lock:
            for seq, pending in list(self._pending_requests.items()):
                if pending is future:
                    del self._pending_requests[seq]
                    break

    def _handle(self, sample):
        data, _publication_handle = sample
        (guid, seq), response = unpack(self.srv_type.Response, data)
        if guid != self._guid:
            return  # a reply to another client of this service
        with self._lock:
            future = self._pending_requests.pop(seq, None)
        if future is not None and not future.done():
            future.set_result(response)

    def service_is_ready(self):
        """rmw_cyclonedds_cpp's check_for_service_reader_writer."""
        if self._writer is None:
            return False
        readers = self._writer.get_matched_subscriptions()
        writers = self._reader.get_matched_publications()
        ids = {
            _user_data(
                getattr(self._writer.get_matched_subscription_data(h), 'qos', None), 'serviceid'
            )
            for h in readers
        } - {None}
        if not ids:
            return bool(readers) and bool(writers)
        return any(
            _user_data(
                getattr(self._reader.get_matched_publication_data(h), 'qos', None), 'serviceid'
            )
            in ids
            for h in writers
        )

    def wait_for_service(self, timeout_sec=None):
        """rclpy's: look every 0.25 s until the service is ready or ``timeout_sec`` passed."""
        sleep_time = 0.25
        left = float('inf') if timeout_sec is None else timeout_sec
        while self.context.ok() and not self.service_is_ready() and left > 0.0:
            time.sleep(min(sleep_time, left))
            left -= sleep_time
        return self.service_is_ready()

#!/usr/bin/env python3
"""Speaks flocke's wire protocol (proto/README.md "The wire protocol") with plain sockets
and python3-protobuf: Hello, a brain, a session of 3 frame batches and a resend, and a
refused protocol version. One line per step; exit 1 with a message on any mismatch.

    protoc --python_out=GEN -I proto proto/api.proto proto/brain_state.proto proto/frame.proto
    python3 tests/proto/python_client.py --server 127.0.0.1:7433 \
        --token "$(cat flocke-data/admin.token)" --proto-dir GEN
"""
import argparse
import socket
import struct
import sys

try:
    from google.protobuf.message import DecodeError
except ImportError:
    sys.exit("python_client: no google.protobuf for this python3: run deploy/install-deps.sh "
             "(it installs python3-protobuf, for /usr/bin/python3)")


class Mismatch(Exception):
    pass


def check(ok, what):
    if not ok:
        raise Mismatch(what)


class Connection:
    """One TCP connection: [u32 big-endian length][Envelope] each way."""

    def __init__(self, pb, address):
        host, port = address.rsplit(":", 1)
        self.pb = pb
        self.sock = socket.create_connection((host, int(port)), timeout=60)
        self.last_id = 0

    def send(self, **request):
        """Sends Request(**request) under a fresh request id, and returns the id."""
        self.last_id += 1
        body = self.pb.Envelope(request_id=self.last_id,
                                request=self.pb.Request(**request)).SerializeToString()
        self.sock.sendall(struct.pack(">I", len(body)) + body)
        return self.last_id

    def receive(self):
        """The next Envelope, or None when the server closed the connection."""
        header = self._read(4, end_ok=True)
        if header is None:
            return None
        (length,) = struct.unpack(">I", header)
        envelope = self.pb.Envelope()
        try:
            envelope.ParseFromString(self._read(length))
        except DecodeError as e:
            raise Mismatch(f"a frame of {length} bytes that is not an Envelope: {e}") from e
        return envelope

    def reply(self, request_id, kind):
        """Waits for the Response to request_id and returns its `kind` field."""
        while True:
            envelope = self.receive()
            check(envelope is not None, f"the server closed the connection (awaiting {kind})")
            body = envelope.WhichOneof("body")
            if body == "event":  # a watch's or a stop's event: not awaited here
                print(f"  (event for request {envelope.request_id}: {envelope.event})")
                continue
            check(envelope.request_id == request_id,
                  f"a reply to request {envelope.request_id}, awaiting {request_id}")
            if body == "error":
                code = self.pb.ErrorCode.Name(envelope.error.code)
                raise Mismatch(f"{kind}: server said {code}: {envelope.error.message}")
            got = envelope.response.WhichOneof("kind")
            check(got == kind, f"a {got} response, expected {kind}")
            return getattr(envelope.response, kind)

    def call(self, kind, **request):
        return self.reply(self.send(**request), kind)

    def _read(self, n, end_ok=False):
        data = b""
        while len(data) < n:
            piece = self.sock.recv(n - len(data))
            if not piece:
                check(end_ok and not data,
                      f"the connection ended inside a frame ({len(data)} of {n} bytes)")
                return None
            data += piece
        return data


def hello(pb, token, version):
    return pb.Hello(protocol_version=version, token=token, client="python_client.py")


def batch(frame_pb, first, count):
    return frame_pb.FrameBatch(first_sequence=first, frames=[
        frame_pb.Frame(sequence=n, time_s=n * 0.02, competence=0.5)
        for n in range(first, first + count)])


def run(pb, frame_pb, args):
    c = Connection(pb, args.server)
    h = c.call("hello", hello=hello(pb, args.token, pb.PROTOCOL_VERSION))
    print(f"hello: {h.principal} ({h.role}) on {h.server}, ping every {h.heartbeat_s} s, "
          f"frames up to {h.max_frame_bytes} bytes")

    b = c.call("brain", create_brain=pb.CreateBrain(name=args.brain, body="freenove"))
    print(f"create brain: {b.name} ({b.body}, {b.preset}), head {b.head.id[:12]}")
    names = [x.name for x in c.call("brains", list_brains=pb.ListBrains()).brains]
    check(args.brain in names, f"list brains: {args.brain} missing from {names}")
    print(f"list brains: {len(names)}, {args.brain} among them")

    s = c.call("session_started",
               start_session=pb.StartSession(brain=args.brain, kind="sim")).session
    print(f"start session: {s.id} from version {s.start_version[:12]}, {s.status}")

    # Three batches sent back to back (within the server's window), then their acks.
    batches = [batch(frame_pb, first, 10) for first in (0, 10, 20)]
    ids = [c.send(append_frames=pb.AppendFrames(session_id=s.id, batch=x)) for x in batches]
    for request_id, sent in zip(ids, batches):
        ack = c.reply(request_id, "frames_ack")
        check(ack.first_sequence == sent.first_sequence and ack.frame_count == 10 and ack.stored,
              f"append frames: ack {ack} for the batch from {sent.first_sequence}")
        print(f"append frames {ack.first_sequence}-{ack.first_sequence + 9}: stored")

    ack = c.call("frames_ack", append_frames=pb.AppendFrames(session_id=s.id, batch=batches[0]))
    check(not ack.stored, "resend: the ack of a batch sent twice says stored=true")
    print(f"resend frames 0-9: acknowledged, stored={ack.stored} (kept once)")

    ended = c.call("session", end_session=pb.EndSession(session_id=s.id))
    check(ended.status == "ended", f"end session: status {ended.status}")
    print(f"end session: {ended.status}")
    shown = c.call("session", show_session=pb.SessionId(session_id=s.id))
    check(shown.frame_count == 30, f"show session: {shown.frame_count} frames, expected 30")
    print(f"show session: {shown.frame_count} frames, {shown.stored_bytes} bytes stored")

    # A second connection whose Hello names another protocol version: refused, then closed.
    bad = Connection(pb, args.server)
    request_id = bad.send(hello=hello(pb, args.token, pb.PROTOCOL_VERSION + 1))
    reply = bad.receive()
    check(reply is not None and reply.WhichOneof("body") == "error",
          f"wrong version: expected an ErrorReply, got {reply}")
    check(reply.request_id == request_id and reply.error.code == pb.PROTOCOL,
          f"wrong version: expected PROTOCOL for request {request_id}, got "
          f"{pb.ErrorCode.Name(reply.error.code)} for request {reply.request_id}")
    check(bad.receive() is None, "wrong version: the server kept the connection open")
    print(f"wrong version: PROTOCOL ({reply.error.message}), connection closed")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", required=True, help="HOST:PORT of flocke-server")
    parser.add_argument("--token", required=True, help="an admin token (admin.token)")
    parser.add_argument("--proto-dir", required=True, help="protoc --python_out folder")
    parser.add_argument("--brain", default="python-example", help="name of the brain to create")
    args = parser.parse_args()
    sys.path.insert(0, args.proto_dir)
    try:
        import api_pb2 as pb  # pylint: disable=import-outside-toplevel
        import frame_pb2 as frame_pb  # pylint: disable=import-outside-toplevel
    except ImportError as e:
        sys.exit(f"python_client: cannot import api_pb2 and frame_pb2 from {args.proto_dir}: {e} "
                 "(run protoc --python_out there; python3-protobuf comes with "
                 "deploy/install-deps.sh)")
    try:
        run(pb, frame_pb, args)
    except (Mismatch, OSError) as e:
        sys.exit(f"python_client: FAILED: {e}")
    print("python_client: all steps passed")


if __name__ == "__main__":
    main()

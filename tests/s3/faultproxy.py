"""A small fault-injecting HTTP/1.1 proxy on 127.0.0.1 for the S3 tests.

It forwards every request to one upstream on 127.0.0.1 (the test's moto
server) and, decided per request by a seeded random generator, instead:

- answers 503 SlowDown without forwarding (`rate_503`);
- closes the connection without forwarding (`rate_drop_before`);
- forwards, then closes the connection without answering
  (`rate_drop_after`): the request took effect, the client cannot know.

`only="PUT"` injects faults into that method's requests only.
`pause_put=N` holds the N-th PUT of a `.parquet` key unforwarded and sets
`paused` (the kill test then SIGKILLs the client mid-upload), until
`release` is set. Counts of requests and of each fault are kept in
`counts`. Only loopback addresses are accepted as upstream.
"""

import http.client
import random
import socket
import socketserver
import threading


class FaultProxy:
    def __init__(self, upstream_port, seed=0, rate_503=0.0, rate_drop_before=0.0,
                 rate_drop_after=0.0, pause_put=None, only=None):
        self.upstream = ("127.0.0.1", upstream_port)
        self.rng = random.Random(seed)
        self.rates = (rate_503, rate_drop_before, rate_drop_after)
        self.pause_put = pause_put
        self.only = only
        self.paused = threading.Event()
        self.release = threading.Event()
        self.lock = threading.Lock()
        self.counts = {"requests": 0, "put": 0, "503": 0, "drop_before": 0, "drop_after": 0}
        proxy = self

        class Handler(socketserver.StreamRequestHandler):
            def handle(self):
                try:
                    while proxy._one(self.rfile, self.connection):
                        pass
                except (ConnectionResetError, BrokenPipeError):
                    pass  # the client went away (the kill test kills it)

        class Server(socketserver.ThreadingTCPServer):
            daemon_threads = True
            allow_reuse_address = True

        self.server = Server(("127.0.0.1", 0), Handler)
        self.port = self.server.server_address[1]
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.release.set()
        self.server.shutdown()
        self.server.server_close()

    def _decide(self, method, path):
        with self.lock:
            self.counts["requests"] += 1
            pause = False
            if method == "PUT":
                self.counts["put"] += 1
                pause = (self.pause_put is not None and path.split("?")[0].endswith(".parquet")
                         and self.counts["put"] >= self.pause_put and not self.paused.is_set())
            x = self.rng.random()
            r503, before, after = self.rates
            if pause:
                return "pause"
            if self.only is not None and method != self.only:
                return "forward"
            if x < r503:
                kind = "503"
            elif x < r503 + before:
                kind = "drop_before"
            elif x < r503 + before + after:
                kind = "drop_after"
            else:
                return "forward"
            self.counts[kind] += 1
            return kind

    def _one(self, rfile, conn):
        """Serves one request; False when the connection is to be closed."""
        line = rfile.readline(65537)
        if not line:
            return False
        method, path, _ = line.decode("latin-1").split(" ", 2)
        headers = []
        while True:
            h = rfile.readline(65537)
            if h in (b"\r\n", b"\n", b""):
                break
            k, v = h.decode("latin-1").split(":", 1)
            headers.append((k.strip(), v.strip()))
        length = int(next((v for k, v in headers if k.lower() == "content-length"), "0"))
        if any(k.lower() == "transfer-encoding" for k, _ in headers):
            raise ValueError("chunked request bodies are not supported by this proxy")
        body = rfile.read(length) if length else b""
        kind = self._decide(method, path)
        if kind == "pause":
            self.paused.set()
            self.release.wait(300)
            return False
        if kind == "drop_before":
            return False
        if kind == "503":
            msg = (b"<?xml version=\"1.0\" encoding=\"UTF-8\"?><Error><Code>SlowDown</Code>"
                   b"<Message>injected</Message></Error>")
            conn.sendall(b"HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/xml\r\n"
                         b"Content-Length: " + str(len(msg)).encode() + b"\r\n\r\n" + msg)
            return True
        up = http.client.HTTPConnection(*self.upstream, timeout=60)
        try:
            up.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
            for k, v in headers:
                up.putheader(k, v)
            up.endheaders(body if body else None)
            resp = up.getresponse()
            data = resp.read()
            out_headers = [(k, v) for k, v in resp.getheaders()
                           if k.lower() not in ("transfer-encoding", "connection", "content-length")]
            status, reason = resp.status, resp.reason
        finally:
            up.close()
        if kind == "drop_after":
            return False
        head = f"HTTP/1.1 {status} {reason}\r\n"
        for k, v in out_headers:
            head += f"{k}: {v}\r\n"
        # HEAD answers announce the object's length but carry no body.
        if method == "HEAD":
            length = next((v for k, v in resp.getheaders() if k.lower() == "content-length"), "0")
            head += f"Content-Length: {length}\r\n\r\n"
            conn.sendall(head.encode("latin-1"))
        else:
            head += f"Content-Length: {len(data)}\r\n\r\n"
            conn.sendall(head.encode("latin-1") + data)
        return True


def free_port():
    """A free TCP port on 127.0.0.1."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]

"""A small load test against a real server on 127.0.0.1: 20 concurrent full-size previews of a
0.25 MP photo (578 x 433, style ``ink``) all succeed; the latencies are printed (``-s``)."""

from __future__ import annotations

import json
import statistics
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor

N = 20


def _post(url: str, body: bytes, ctype: str, timeout: float = 120):
    req = urllib.request.Request(url, data=body, headers={"Content-Type": ctype}, method="POST")
    with urllib.request.urlopen(req, timeout=timeout) as r:
        return r.status, r.read()


def test_twenty_concurrent_previews_of_a_quarter_megapixel_photo(live_server, quarter_mp_jpeg):
    assert live_server.url.startswith("http://127.0.0.1:")  # loopback only
    status, data = _post(f"{live_server.url}/api/photo?name=load.jpg", quarter_mp_jpeg, "image/jpeg")
    photo = json.loads(data)
    assert status == 200 and photo["work_width"] * photo["work_height"] == 578 * 433
    for label, extra in (("full size 578x433", {}), ("drag preview 384x288", {"max_side": 384})):
        body = json.dumps({"photo": photo["id"], "style": "ink", "params": {}, **extra}).encode()

        def one(_):
            t0 = time.perf_counter()
            status, png = _post(f"{live_server.url}/api/sketch", body, "application/json")
            return status, png[:8], time.perf_counter() - t0

        t0 = time.perf_counter()
        with ThreadPoolExecutor(N) as pool:
            results = list(pool.map(one, range(N)))
        wall = time.perf_counter() - t0
        assert [r[0] for r in results] == [200] * N
        assert all(r[1] == b"\x89PNG\r\n\x1a\n" for r in results)
        lat = sorted(r[2] for r in results)
        print(f"\nload: {N} concurrent ink previews of a 0.25 MP photo, {label}: median "
              f"{statistics.median(lat):.2f} s, min {lat[0]:.2f} s, max {lat[-1]:.2f} s, "
              f"all {N} done in {wall:.2f} s")
        assert wall < 120

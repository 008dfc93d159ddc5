#!/usr/bin/env python3
"""A hub in user space with netem's impairments, for kernels without sch_netem.

    netns_hub.py --ports p1,p2,... --impair p2,p3,... --spec "delay 2ms 1ms loss 5% duplicate 1% reorder 25%"
                 --stats FILE

Runs in the bridge namespace of tools/netns_fleet.sh in place of the Linux bridge: every Ethernet
frame that arrives on one port goes out on every other (a hub), through an AF_PACKET socket per
port. A frame crossing an impaired port is impaired once for each impaired link it crosses (the
station's own link in, the receiver's link out), as `tc qdisc ... netem SPEC` on both ends of
those links would: lost with the loss probability, duplicated with the duplicate probability,
sent at once with the reorder probability, else after delay ± jitter (uniform, at least 0).
netem's correlations are not modelled. Stops on SIGTERM or SIGINT and writes FILE (JSON counts).
"""
import argparse
import heapq
import json
import random
import re
import select
import signal
import socket
import time

ETH_P_ALL = 0x0003
PACKET_OUTGOING = 4


def parse_spec(spec):
    """The netem options this hub models, from a netem SPEC string."""
    out = {"delay_s": 0.0, "jitter_s": 0.0, "loss": 0.0, "duplicate": 0.0, "reorder": 0.0}
    words = spec.split()

    def seconds(w):
        m = re.fullmatch(r"([\d.]+)(us|ms|s)?", w)
        if not m:
            raise ValueError(f"bad time '{w}'")
        return float(m.group(1)) * {"us": 1e-6, "ms": 1e-3, "s": 1.0, None: 1e-6}[m.group(2)]

    def percent(w):
        if not w.endswith("%"):
            raise ValueError(f"expected a percentage, got '{w}'")
        return float(w[:-1]) / 100.0

    i = 0
    while i < len(words):
        w = words[i]
        if w == "delay":
            out["delay_s"] = seconds(words[i + 1]); i += 2
            if i < len(words) and re.fullmatch(r"[\d.]+(us|ms|s)?", words[i]):
                out["jitter_s"] = seconds(words[i]); i += 1
            if i < len(words) and words[i].endswith("%"):
                i += 1  # the correlation: not modelled
        elif w in ("loss", "duplicate", "reorder"):
            out[w] = percent(words[i + 1]); i += 2
            if i < len(words) and words[i].endswith("%"):
                i += 1
        else:
            raise ValueError(f"netns_hub: unsupported netem option '{w}'")
    return out


def without_udp_checksum(frame):
    """An IPv4 UDP frame with its checksum field 0 ("none", RFC 768). A veth hands packet sockets
    frames whose checksum the sender left to offload (a partial sum); sent on as they are, the
    receiver would drop them. Non-first fragments hold no UDP header."""
    if len(frame) < 34 or frame[12:14] != b"\x08\x00" or frame[23] != 17:
        return frame
    if (int.from_bytes(frame[20:22], "big") & 0x1FFF) != 0:
        return frame
    udp = 14 + (frame[14] & 0x0F) * 4
    if len(frame) < udp + 8:
        return frame
    return frame[:udp + 6] + b"\x00\x00" + frame[udp + 8:]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ports", required=True)
    ap.add_argument("--impair", default="")
    ap.add_argument("--spec", default="")
    ap.add_argument("--stats", required=True)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    spec = parse_spec(a.spec)
    rng = random.Random(a.seed)
    impaired = set(filter(None, a.impair.split(",")))
    socks = {}
    for name in a.ports.split(","):
        s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
        s.bind((name, 0))
        s.setblocking(False)
        socks[name] = s
    by_fd = {s.fileno(): name for name, s in socks.items()}
    stats = {"spec": spec, "frames_in": 0, "copies_out": 0, "lost": 0, "duplicated": 0, "sent_at_once": 0}
    running = [True]

    def stop(*_):
        running[0] = False
    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)

    queue, seq = [], 0

    def link(copies):
        """One impaired link: each copy lost, duplicated, and delayed or not."""
        out = []
        for delay in copies:
            if rng.random() < spec["loss"]:
                stats["lost"] += 1
                continue
            n = 2 if rng.random() < spec["duplicate"] else 1
            stats["duplicated"] += n - 1
            for _ in range(n):
                if rng.random() < spec["reorder"]:
                    stats["sent_at_once"] += 1
                    out.append(delay)
                else:
                    j = rng.uniform(-spec["jitter_s"], spec["jitter_s"])
                    out.append(delay + max(0.0, spec["delay_s"] + j))
        return out

    # Ready to forward: the launcher waits for this file.
    with open(a.stats + ".ready", "w") as f:
        f.write("ready\n")
    while running[0]:
        timeout = 0.5
        if queue:
            timeout = max(0.0, min(timeout, queue[0][0] - time.monotonic()))
        try:
            ready, _, _ = select.select(list(socks.values()), [], [], timeout)
        except InterruptedError:
            continue
        now = time.monotonic()
        for s in ready:
            src = by_fd[s.fileno()]
            while True:
                try:
                    frame, addr = s.recvfrom(65535)
                except (BlockingIOError, InterruptedError):
                    break
                if addr[2] == PACKET_OUTGOING:
                    continue
                stats["frames_in"] += 1
                frame = without_udp_checksum(frame)
                first = link([0.0]) if src in impaired else [0.0]
                for dst in socks:
                    if dst == src:
                        continue
                    for delay in (link(first) if dst in impaired else first):
                        heapq.heappush(queue, (now + delay, seq, dst, frame))
                        seq += 1
        now = time.monotonic()
        while queue and queue[0][0] <= now:
            _, _, dst, frame = heapq.heappop(queue)
            try:
                socks[dst].send(frame)
                stats["copies_out"] += 1
            except OSError:
                pass
    with open(a.stats, "w") as f:
        json.dump(stats, f, indent=1)


if __name__ == "__main__":
    main()

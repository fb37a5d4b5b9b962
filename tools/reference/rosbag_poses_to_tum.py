#!/usr/bin/python3
"""Extract geometry_msgs/PoseStamped topics of a ROS 1 bag (format 2.0) into TUM trajectory files.

Why: evo's saved `*_rpe-for-each.zip` results (evo test data, Feb 2018) were computed from the
topics `groundtruth`, `ORB-SLAM` and `S-PTAM` of evo's `test/data/ROS_example.bag`, which is not part
of ../shared/data. This tool turns those topics into plain TUM files once, so that the C++ tests can
reproduce the results without ROS (tests/data/postopt/evo_bag/).

Stamps: evo 2018 (`file_interface.read_bag_trajectory`) used the bag's *record* time of each
message (today's evo uses `header.stamp`; in ROS_example.bag the two are equal); we write the
record time as exact decimal `secs.nsecs` (9 digits).
Messages are written in record-time order (stable for equal times), as rosbag's read_messages
yields them.

Only the standard library is used: the bag format is read directly (records, chunks with
compression `none` or `bz2`; `lz4` chunks are refused with a clear error).

Usage: rosbag_poses_to_tum.py BAG TOPIC OUT.txt [TOPIC OUT.txt ...]
"""

import bz2
import os
import struct
import sys

MAGIC = b"#ROSBAG V2.0\n"
OP_MSG_DATA = 0x02
OP_CHUNK = 0x05
OP_CONNECTION = 0x07
POSE_STAMPED = "geometry_msgs/PoseStamped"


class BagError(Exception):
    pass


def parse_header(buf, where):
    """A record header is a sequence of (uint32 length, b'name=value')."""
    fields = {}
    pos = 0
    while pos < len(buf):
        if pos + 4 > len(buf):
            raise BagError("%s: truncated header field length" % where)
        (n,) = struct.unpack_from("<I", buf, pos)
        pos += 4
        field = buf[pos:pos + n]
        if len(field) != n or b"=" not in field:
            raise BagError("%s: malformed header field" % where)
        name, value = field.split(b"=", 1)
        fields[name.decode("ascii")] = value
        pos += n
    return fields


def iter_records(buf, where):
    """Yields (header fields, data bytes) of consecutive records in buf."""
    pos = 0
    while pos < len(buf):
        if pos + 4 > len(buf):
            raise BagError("%s: truncated record at byte %d" % (where, pos))
        (hlen,) = struct.unpack_from("<I", buf, pos)
        header = buf[pos + 4:pos + 4 + hlen]
        pos += 4 + hlen
        if len(header) != hlen or pos + 4 > len(buf):
            raise BagError("%s: truncated record header at byte %d" % (where, pos))
        (dlen,) = struct.unpack_from("<I", buf, pos)
        data = buf[pos + 4:pos + 4 + dlen]
        if len(data) != dlen:
            raise BagError("%s: truncated record data at byte %d" % (where, pos))
        pos += 4 + dlen
        yield parse_header(header, where), data


def op_of(fields, where):
    if "op" not in fields or len(fields["op"]) != 1:
        raise BagError("%s: record without op code" % where)
    return fields["op"][0]


def read_bag(path):
    """Returns ({conn id: (topic, type)}, [(conn id, secs, nsecs, data)]) in file order."""
    with open(path, "rb") as f:
        raw = f.read()
    if not raw.startswith(MAGIC):
        raise BagError("%s: not a ROS bag 2.0 file" % path)
    connections = {}
    messages = []

    def handle(fields, data, where, in_chunk):
        op = op_of(fields, where)
        if op == OP_CONNECTION:
            conn = struct.unpack("<I", fields["conn"])[0]
            info = parse_header(data, where)
            connections[conn] = (fields["topic"].decode("utf-8"), info["type"].decode("ascii"))
        elif op == OP_MSG_DATA:
            conn = struct.unpack("<I", fields["conn"])[0]
            secs, nsecs = struct.unpack("<II", fields["time"])
            messages.append((conn, secs, nsecs, data))
        elif op == OP_CHUNK and not in_chunk:
            compression = fields["compression"].decode("ascii")
            if compression == "none":
                body = data
            elif compression == "bz2":
                body = bz2.decompress(data)
            else:
                raise BagError("%s: chunk compression '%s' is not supported" % (where, compression))
            size = struct.unpack("<I", fields["size"])[0]
            if len(body) != size:
                raise BagError("%s: chunk is %d bytes, header says %d" % (where, len(body), size))
            for sub_fields, sub_data in iter_records(body, where + " (chunk)"):
                handle(sub_fields, sub_data, where + " (chunk)", True)

    for fields, data in iter_records(raw[len(MAGIC):], path):
        handle(fields, data, path, False)
    return connections, messages


def read_string(buf, pos, where):
    (n,) = struct.unpack_from("<I", buf, pos)
    if pos + 4 + n > len(buf):
        raise BagError("%s: truncated string" % where)
    return buf[pos + 4:pos + 4 + n], pos + 4 + n


def decode_pose_stamped(data, where):
    """seq, stamp, frame_id, then position xyz and orientation xyzw (float64)."""
    _, pos = read_string(data, 12, where)
    if len(data) != pos + 7 * 8:
        raise BagError("%s: PoseStamped message of %d bytes" % (where, len(data)))
    return struct.unpack_from("<7d", data, pos)


def main(argv):
    if len(argv) < 4 or len(argv) % 2 != 0:
        sys.stderr.write(__doc__)
        return 2
    bag = argv[1]
    connections, messages = read_bag(bag)
    # Connection records appear in chunks and again at the end of the file; a message may also be
    # indexed twice if the bag is malformed - we count on the file holding each message once.
    for topic, out in zip(argv[2::2], argv[3::2]):
        conns = {c for c, (t, _) in connections.items() if t == topic}
        if not conns:
            raise BagError("%s: no topic '%s' (topics: %s)" % (
                bag, topic, ", ".join(sorted({t for t, _ in connections.values()}))))
        for c in conns:
            if connections[c][1] != POSE_STAMPED:
                raise BagError("%s: topic '%s' is %s, not %s" % (bag, topic, connections[c][1],
                                                                 POSE_STAMPED))
        selected = [m for m in messages if m[0] in conns]
        selected.sort(key=lambda m: (m[1], m[2]))  # stable: equal record times keep file order
        lines = []
        for _, secs, nsecs, data in selected:
            px, py, pz, qx, qy, qz, qw = decode_pose_stamped(data, "%s topic %s" % (bag, topic))
            lines.append("%d.%09d %s\n" % (secs, nsecs, " ".join(
                repr(v) for v in (px, py, pz, qx, qy, qz, qw))))
        with open(out + ".tmp", "w") as f:
            f.write("# %s topic %s: bag record time, position, quaternion xyzw\n" % (
                bag.rsplit("/", 1)[-1], topic))
            f.writelines(lines)
        os.replace(out + ".tmp", out)
        print("%s: %d poses" % (out, len(lines)))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except BagError as e:
        sys.stderr.write("error: %s\n" % e)
        sys.exit(1)

"""An independent reader of mantis recordings: decodes every message of an MCAP file.

Usage: read_mcap.py FILE.mcap

CBOR channels (message encoding `cbor`, one per Zenoh key expression) must decode with cbor2;
protobuf channels (the Foxglove schemas) must parse against the FileDescriptorSet their schema
record carries, without unknown fields. A file without a footer (its recording process was
killed) is read linearly up to its last complete record. Prints one JSON object on stdout:

    {"complete": bool, "messages": n, "topics": {topic: count}, "schemas": {topic: name},
     "cbor": n, "protobuf": n, "errors": [...], "ended_early": str | null,
     "transitions": [[sequence, uid, previous, status, path], ...],
     "images": [[width, height, encoding, bytes], ...]}
"""

import json
import sys

import cbor2
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.unknown_fields import UnknownFieldSet
from mcap.exceptions import McapError
from mcap.reader import NonSeekingReader, make_reader

FOOTER_AND_MAGIC = 8 + 20 + 8


def has_footer(path):
    with open(path, "rb") as f:
        f.seek(0, 2)
        if f.tell() < FOOTER_AND_MAGIC + 8:
            return False
        f.seek(-8, 2)
        return f.read(8) == b"\x89MCAP0\r\n"


class ProtobufDecoder:
    """Message classes built from the schemas' own descriptors."""

    def __init__(self):
        self.classes = {}

    def decode(self, schema, data):
        cls = self.classes.get(schema.id)
        if cls is None:
            fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
            pool = descriptor_pool.DescriptorPool()
            for fd in fds.file:
                pool.Add(fd)
            cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
            self.classes[schema.id] = cls
        msg = cls.FromString(data)
        unknown = len(UnknownFieldSet(msg))
        if unknown:
            raise ValueError(f"{unknown} unknown fields for {schema.name}")
        return msg


def main() -> int:
    path = sys.argv[1]
    complete = has_footer(path)
    out = {
        "complete": complete,
        "messages": 0,
        "topics": {},
        "schemas": {},
        "cbor": 0,
        "protobuf": 0,
        "errors": [],
        "ended_early": None,
        "transitions": [],
        "images": [],
    }
    protobuf = ProtobufDecoder()
    with open(path, "rb") as f:
        reader = make_reader(f) if complete else NonSeekingReader(f)
        messages = reader.iter_messages(log_time_order=False)
        while True:
            try:
                schema, channel, message = next(messages)
            except StopIteration:
                break
            except McapError as e:
                # EndOfFile (a truncated record) or a torn chunk at the end of a killed recording.
                out["ended_early"] = f"{type(e).__name__}: {e}"
                break
            out["messages"] += 1
            topic = channel.topic
            out["topics"][topic] = out["topics"].get(topic, 0) + 1
            try:
                if channel.message_encoding == "cbor":
                    value = cbor2.loads(message.data)
                    out["cbor"] += 1
                    if topic.endswith("/executive/status"):
                        out["transitions"].append(
                            [value["sequence"], value["uid"], value["previous"],
                             value["status"], value["path"]]
                        )
                elif channel.message_encoding == "protobuf" and schema is not None:
                    out["schemas"][topic] = schema.name
                    msg = protobuf.decode(schema, message.data)
                    out["protobuf"] += 1
                    if schema.name == "foxglove.RawImage":
                        out["images"].append([msg.width, msg.height, msg.encoding, len(msg.data)])
                else:
                    out["errors"].append(f"{topic}: unexpected encoding {channel.message_encoding}")
            except Exception as e:
                out["errors"].append(f"{topic}: {type(e).__name__}: {e}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())

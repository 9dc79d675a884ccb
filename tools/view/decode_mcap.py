#!/usr/bin/env python3
"""Decode every message of an msk-view .mcap against Foxglove's schemas.

Every message: parse its JSON and, for foxglove.* schemas, rebuild it as
the foxglove-sdk message class (foxglove.messages: strict constructors, so
an unknown or mistyped field fails) and encode it to Foxglove's protobuf.
Validate against the channel's JSON Schema (Foxglove's published schema
for foxglove.* channels, which also checks required fields) the first
message of each channel and every --validate-every'th after it (1: all;
full validation of large scenes takes about 60 ms a message). Prints
per-topic counts; exits 1 on the first message that does not decode.

    python decode_mcap.py FILE.mcap [--expect-frames N] [--validate-every K]

Run through tools/view/run_decode.sh, which makes the venv under target/.
"""
import argparse
import json
import sys
from collections import Counter

import jsonschema
from mcap.reader import make_reader
import foxglove.messages as fm


def enum_class(parent_title, enum_title):
    # foxglove.LinePrimitive + foxglove.LineType -> LinePrimitiveLineType
    parent = parent_title.split(".")[-1]
    name = enum_title.split(".")[-1]
    return getattr(fm, parent + name, None) or getattr(fm, name)


def camel(const_title):
    # LINE_STRIP -> LineStrip
    return "".join(p.capitalize() for p in const_title.lower().split("_"))


def build(value, schema, parent_title=""):
    """Rebuild a JSON value as foxglove-sdk objects following the schema."""
    title = schema.get("title", "")
    if "oneOf" in schema and all("const" in o for o in schema["oneOf"]):
        const = next(o for o in schema["oneOf"] if o["const"] == value)
        return getattr(enum_class(parent_title, title), camel(const["title"]))
    kind = schema.get("type")
    if kind == "array":
        return [build(v, schema["items"], parent_title) for v in value]
    if kind == "object":
        if title == "time":
            return fm.Timestamp(sec=value["sec"], nsec=value["nsec"])
        if title == "duration":
            return fm.Duration(sec=value["sec"], nsec=value["nsec"])
        cls = getattr(fm, title.split(".")[-1]) if title.startswith("foxglove.") else None
        if cls is None:
            raise ValueError(f"object without a Foxglove type: {title!r}")
        props = schema.get("properties", {})
        unknown = set(value) - set(props)
        if unknown:
            raise ValueError(f"{title}: fields not in the schema: {sorted(unknown)}")
        kwargs = {k: build(v, props[k], title) for k, v in value.items()}
        return cls(**kwargs)
    return value


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("--expect-frames", type=int, help="messages on /tf")
    ap.add_argument("--validate-every", type=int, default=10, help="JSON Schema check of every K-th message per channel")
    args = ap.parse_args()
    counts = Counter()
    validators = {}
    validated = Counter()
    with open(args.file, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            if schema is None or schema.encoding != "jsonschema" or channel.message_encoding != "json":
                print(f"{channel.topic}: not JSON/jsonschema", file=sys.stderr)
                return 1
            key = schema.id
            if key not in validators:
                doc = json.loads(schema.data)
                jsonschema.Draft202012Validator.check_schema(doc)
                validators[key] = (doc, jsonschema.Draft202012Validator(doc))
            doc, validator = validators[key]
            try:
                value = json.loads(message.data)
                if counts[(channel.topic, schema.name)] % max(args.validate_every, 1) == 0:
                    validator.validate(value)
                    validated[channel.topic] += 1
                if schema.name.startswith("foxglove."):
                    if doc.get("title") != schema.name:
                        raise ValueError(f"schema title {doc.get('title')!r} is not {schema.name!r}")
                    obj = build(value, doc)
                    if not isinstance(obj, getattr(fm, schema.name.split(".")[-1])):
                        raise ValueError("not rebuilt as " + schema.name)
                    obj.encode()
                elif not isinstance(value, dict):
                    raise ValueError("not a JSON object")
            except Exception as e:  # noqa: BLE001 - report any decode failure
                print(f"{channel.topic} at {message.log_time} ns: {e}", file=sys.stderr)
                return 1
            counts[(channel.topic, schema.name)] += 1
    for (topic, name), n in sorted(counts.items()):
        print(f"{topic}\t{name}\t{n}")
    total = sum(counts.values())
    print(f"decoded {total} messages on {len(counts)} channels "
          f"({sum(validated.values())} also validated against their JSON Schema)")
    if args.expect_frames is not None:
        tf = sum(n for (t, _), n in counts.items() if t == "/tf")
        if tf != args.expect_frames:
            print(f"/tf has {tf} messages; expected {args.expect_frames}", file=sys.stderr)
            return 1
    return 0 if total else 1


if __name__ == "__main__":
    sys.exit(main())

"""Reads DIR/run.mcap with the `mcap` package (a third-party reader) and checks it against
DIR/summary.json: every channel has a JSON schema and JSON messages that parse and carry the
schema's required fields; the expected channels are there; `/epoch` has one message an epoch;
the resolved scenario is attached. Prints each channel's schema and message count.

    python tools/verify_mcap.py DIR
"""

import json
import sys
from collections import Counter
from pathlib import Path

from mcap.reader import make_reader


def main(directory: Path) -> None:
    summary = json.loads((directory / "summary.json").read_text())
    epochs = summary.get("epochs")
    counts: Counter = Counter()
    schemas = {}
    with open(directory / "run.mcap", "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        assert header.library.startswith("cagewear"), header.library
        for schema, channel, message in reader.iter_messages():
            assert channel.message_encoding == "json", channel
            assert schema is not None and schema.encoding == "jsonschema", channel.topic
            if channel.topic not in schemas:
                schemas[channel.topic] = json.loads(schema.data)
            body = json.loads(message.data)
            for key in schemas[channel.topic].get("required", []):
                assert key in body, f"{channel.topic}: message lacks {key}"
            counts[channel.topic] += 1
        attachments = [a.name for a in reader.iter_attachments()]
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert "scenario.resolved.toml" in attachments, attachments
    assert "cagewear" in metadata, metadata
    expected = {"/cage", "/pockets", "/land", "/wear_rates", "/power", "/ball/00"}
    if epochs is not None:
        expected.add("/epoch")
        assert counts["/epoch"] == len(epochs), (counts["/epoch"], len(epochs))
    missing = expected - counts.keys()
    assert not missing, f"channels missing: {missing}"
    samples = counts["/cage"]
    assert samples > 0
    for topic in counts:
        if topic.startswith("/ball/") or topic in {"/pockets", "/land", "/wear_rates", "/power"}:
            assert counts[topic] == samples, (topic, counts[topic], samples)
    print(f"{directory / 'run.mcap'}: {len(counts)} channels")
    for topic in sorted(counts):
        print(f"  {topic:<12} {schemas[topic].get('title', '?'):<18} {counts[topic]:>8} messages")


if __name__ == "__main__":
    main(Path(sys.argv[1]))

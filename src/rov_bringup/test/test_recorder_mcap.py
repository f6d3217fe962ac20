"""
The recorder's MCAP writer reads back as the `mcap` Writer's own file.

rov_bringup.recorder.McapRecording appends messages in blocks; the file must hold the same
messages, indexes and statistics.
"""

import random

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from rov_bringup.recorder import MCAP_BATCH, McapRecording
from rov_msgs_py.msg import Float64MultiArray, Odometry


def _messages(n):
    rng = random.Random(3)
    out = []
    for i in range(n):
        channel = rng.randrange(2)
        size = rng.randrange(1, 2000)
        out.append((channel, 1_000_000 * i + rng.randrange(0, 500_000), rng.randbytes(size)))
    return out


def _write_reference(path, schemas, messages):
    with open(path, 'wb') as fh:
        w = Writer(fh, compression=CompressionType.ZSTD)
        w.start(profile='ros2', library='reference')
        ids = []
        for topic, name, text in schemas:
            sid = w.register_schema(name=name, encoding='ros2msg', data=text)
            ids.append(w.register_channel(topic=topic, message_encoding='cdr', schema_id=sid))
        for channel, t, data in messages:
            w.add_message(channel_id=ids[channel], log_time=t, publish_time=t, data=data)
        w.finish()


def _read(path):
    with open(path, 'rb') as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        in_order = [
            (c.topic, m.log_time, m.publish_time, m.data)
            for _, c, m in reader.iter_messages(log_time_order=False)
        ]
        by_time = [(c.topic, m.log_time, m.data) for _, c, m in reader.iter_messages()]
        fh.seek(0)
        topic_only = [c.topic for _, c, _ in make_reader(fh).iter_messages(topics=['/b'])]
    stats = summary.statistics
    return (
        in_order,
        by_time,
        topic_only,
        stats.message_count,
        stats.message_start_time,
        stats.message_end_time,
        {summary.channels[k].topic: v for k, v in stats.channel_message_counts.items()},
        len(summary.chunk_indexes),
    )


def test_bulk_written_mcap_reads_back_as_the_writers_own(tmp_path):
    messages = _messages(4 * MCAP_BATCH + 7)  # several blocks, several 1 MiB chunks
    rec = McapRecording(tmp_path / 'bulk.mcap')
    ids = [rec.channel('/a', Odometry), rec.channel('/b', Float64MultiArray)]
    for channel, t, data in messages:
        rec.write(ids[channel], data, t)
    rec.close()
    from rov_msgs_py.serialization import message_definition, type_name

    schemas = [
        ('/a', type_name(Odometry), message_definition(Odometry).encode()),
        ('/b', type_name(Float64MultiArray), message_definition(Float64MultiArray).encode()),
    ]
    _write_reference(tmp_path / 'reference.mcap', schemas, messages)
    got, want = _read(tmp_path / 'bulk.mcap'), _read(tmp_path / 'reference.mcap')
    assert got[0] == want[0] and len(got[0]) == len(messages)
    assert got[1:7] == want[1:7]
    assert got[7] >= 2  # the chunk size was crossed: more than one chunk, each indexed

"""A plain Cyclone DDS participant (no ROS) reading ROS 2 topics by their DDS names."""
import os
import threading
import time

from cyclone_types import cyclone_uri_loopback


class CycloneReader:
    def __init__(self, reader):
        self._reader = reader
        self._lock = threading.Lock()
        self._samples = []

    def poll(self):
        for s in self._reader.take(N=100):
            with self._lock:
                self._samples.append((time.monotonic(), s))

    @property
    def samples(self):
        with self._lock:
            return [s for _, s in self._samples]

    def __len__(self):
        with self._lock:
            return len(self._samples)


class CyclonePeer:
    """One Cyclone DomainParticipant on `lo`, polled by a thread."""

    def __init__(self, domain_id):
        os.environ["CYCLONEDDS_URI"] = cyclone_uri_loopback()
        from cyclonedds.domain import DomainParticipant

        self.participant = DomainParticipant(domain_id)
        self._readers = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="cyclone-poll", daemon=True)
        self._thread.start()

    def reader(self, dds_topic, idl_type, depth=1000, transient_local=False):
        from cyclonedds.core import Policy, Qos
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic

        qos = Qos(
            Policy.Reliability.Reliable(max_blocking_time=1_000_000_000),
            Policy.History.KeepLast(depth),
            Policy.Durability.TransientLocal if transient_local else Policy.Durability.Volatile,
        )
        topic = Topic(self.participant, dds_topic, idl_type)
        r = CycloneReader(DataReader(self.participant, topic, qos=qos))
        self._readers.append(r)
        return r

    def writer(self, dds_topic, idl_type, depth=100):
        from cyclonedds.core import Policy, Qos
        from cyclonedds.pub import DataWriter
        from cyclonedds.topic import Topic

        qos = Qos(Policy.Reliability.Reliable(max_blocking_time=1_000_000_000),
                  Policy.History.KeepLast(depth), Policy.Durability.Volatile)
        return DataWriter(self.participant, Topic(self.participant, dds_topic, idl_type), qos=qos)

    def matched_publications(self, cyc_reader):
        return len(cyc_reader._reader.get_matched_publications())

    def _run(self):
        while not self._stop.is_set():
            for r in list(self._readers):
                try:
                    r.poll()
                except Exception:
                    pass
            time.sleep(0.01)

    def close(self):
        self._stop.set()
        self._thread.join(timeout=5)
        self._readers.clear()
        self.participant = None

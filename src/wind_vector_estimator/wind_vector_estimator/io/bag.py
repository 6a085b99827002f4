"""ROS 2 bags (rosbag2 storage: MCAP ``.mcap`` or sqlite3 ``.db3``) in and out.

Pure Python with the `rosbags <https://pypi.org/project/rosbags/>`_ library: no rclpy,
no rosbag2. The wind_msgs types are registered in rosbags' typestore from the
package's own ``.msg`` files (found through the ament index, or given as a directory),
so the definitions are never written twice; std_msgs and geometry_msgs come with
rosbags' Jazzy store.

* :func:`read_motor_bag`: the ``<namespace>/<rotor>/motor_state`` topics
  (wind_msgs/MotorState) as the columns of a motor log (:mod:`.motor_log`), one row per
  stamp, with each sample's sequence and frame. The bag's own message definitions are
  used to decode it (a bag recorded before a field was added still reads).
* :class:`BagWriter`: messages (rosbags objects or CDR bytes, e.g. from rclpy's
  ``serialize_message``) into one ``.mcap`` or ``.db3`` file.

rosbags is imported when a bag is read or written, not with this module (its import
costs a few tenths of a second that a CSV replay does not pay).
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE
from wind_vector_estimator.core.timebase import NS_PER_S
from wind_vector_estimator.io.motor_log import LogError

MOTOR_STATE = "wind_msgs/msg/MotorState"
MOTOR_STATE_BATCH = "wind_msgs/msg/MotorStateBatch"
ROTOR_AIRFLOW = "wind_msgs/msg/RotorAirflow"
WIND_ESTIMATE = "wind_msgs/msg/WindEstimate"
TWIST = "geometry_msgs/msg/TwistWithCovarianceStamped"
#: Bag file suffixes and their rosbag2 storage.
STORAGE = {".mcap": "MCAP", ".db3": "SQLITE3"}


class BagError(LogError):
    """A bag that cannot be read or written; the message says what and where."""


def is_bag(path: str | Path) -> bool:
    """Is ``path`` a bag file (by its suffix) or a rosbag2 directory?"""
    p = Path(path)
    return p.suffix in STORAGE or (p.is_dir() and (p / "metadata.yaml").is_file())


def topic_name(namespace: str, name: str) -> str:
    """The absolute topic ``name`` in ``namespace`` ('' or '/' for the root)."""
    ns = namespace.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"


def wind_msgs_directory() -> Path:
    """The installed wind_msgs ``msg`` directory (ament index)."""
    from ament_index_python.packages import (
        PackageNotFoundError,
        get_package_share_directory,
    )

    try:
        return Path(get_package_share_directory("wind_msgs")) / "msg"
    except (PackageNotFoundError, LookupError, ValueError) as exc:
        raise BagError("the wind_msgs package is not installed (source the workspace): "
                       f"{exc}") from None


@lru_cache(maxsize=4)
def typestore(msg_directory: Path | None = None):
    """rosbags' Jazzy typestore with the wind_msgs types of ``msg_directory`` (default:
    the installed package's) registered."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    directory = Path(msg_directory) if msg_directory is not None else wind_msgs_directory()
    files = sorted(directory.glob("*.msg"))
    if not files:
        raise BagError(f"no .msg files in {directory}")
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for f in files:
        types.update(get_types_from_msg(f.read_text(), f"wind_msgs/msg/{f.stem}"))
    store.register(types)
    return store


def twist_covariance(velocity_covariance) -> list[float]:
    """TwistWithCovariance's 6x6 covariance (row-major) of a linear velocity with the 3x3
    ``velocity_covariance`` (row-major, 9 numbers); the angular part is unknown
    (:data:`UNOBSERVED_VARIANCE` on its diagonal)."""
    cov = [0.0] * 36
    for i in range(3):
        for j in range(3):
            cov[6 * i + j] = float(velocity_covariance[3 * i + j])
        cov[6 * (i + 3) + i + 3] = UNOBSERVED_VARIANCE
    return cov


# ------------------------------------------------------------------------ reading
@dataclass
class MotorBag:
    """The motor samples of a bag as motor-log columns.

    Attributes
    ----------
    columns : dict of str to ndarray
        ``time`` [s] (the stamps, as the observer node converts them), per rotor i
        (1-based, the order of ``rotors``) ``current_i`` [A], ``omega_i`` [rad/s],
        ``angle_i`` [rad], and ``voltage_i`` [V] where the bag's MotorState has that
        field (0, unknown, as NaN); NaN where rotor i has no sample at a row's stamp.
    stamps : ndarray of int64
        Each row's stamp [ns].
    sequence : dict of str to ndarray of int64
        Each rotor's MotorState.sequence per row (-1 where it has no sample).
    frame_id : dict of str to str
        Each rotor's frame (of its first sample).
    missing : int
        Rotor samples missing: rows where a rotor has no message with the row's stamp
        (its cells are NaN, so the estimator flags them).
    duplicates : int
        Samples dropped because their rotor had one with the same stamp already.
    """

    columns: dict[str, np.ndarray]
    stamps: np.ndarray
    sequence: dict[str, np.ndarray]
    frame_id: dict[str, str]
    missing: int = 0
    duplicates: int = 0
    topics: dict[str, str] = field(default_factory=dict)  # rotor -> its topic


def _reader_typestore(connections):
    """A typestore that decodes the bag's connections with the bag's own definitions
    (falling back to the installed wind_msgs for a bag that has none)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for c in connections:
        if c.msgdef is not None and c.msgdef.data and c.msgdef.format.name == "MSG":
            types.update(get_types_from_msg(c.msgdef.data, c.msgtype))
    if MOTOR_STATE not in types:
        return typestore()
    store.register({k: v for k, v in types.items() if k not in store.types})
    return store


def read_motor_bag(path: str | Path, rotors: list[str], namespace: str = ""
                   ) -> MotorBag:
    """The ``<namespace>/<rotor>/motor_state`` samples of the bag ``path`` (a ``.mcap``
    or ``.db3`` file, or a rosbag2 directory), one row per stamp in the order the
    stamps first appear in the bag (as the nodes receive them: a stamp that goes back
    gives a row whose time goes back, which the estimator flags). A rotor's
    ``motor_state/batch`` messages (wind_msgs/MotorStateBatch) count as their samples,
    in their order, at the batch's place in the bag."""
    from rosbags.rosbag2 import Reader

    path = Path(path)
    if not path.exists():
        raise BagError(f"input file not found: {path}")
    topics = {topic_name(namespace, f"{r}/motor_state"): k for k, r in enumerate(rotors)}
    batches = {topic_name(namespace, f"{r}/motor_state/batch"): k
               for k, r in enumerate(rotors)}
    try:
        with Reader(path) as reader:
            found = {c.topic: c for c in reader.connections}
            batch_of = {k: t for t, k in batches.items()
                        if t in found and found[t].msgtype == MOTOR_STATE_BATCH}
            missing = [t for t, k in topics.items() if t not in found and k not in batch_of]
            if missing:
                have = ", ".join(sorted(found)) or "none"
                raise BagError(f"{path}: no topic {', '.join(missing)} (the params give "
                               f"rotors {', '.join(rotors)}, namespace "
                               f"'{namespace or '/'}'; topics in the bag: {have})")
            wrong = [f"{t} is {found[t].msgtype}" for t in topics
                     if t in found and found[t].msgtype != MOTOR_STATE]
            if wrong:
                raise BagError(f"{path}: {', '.join(wrong)}, not {MOTOR_STATE}")
            conns = [c for c in reader.connections if c.topic in topics
                     or (c.topic in batches and batches[c.topic] in batch_of)]
            store = _reader_typestore(conns)
            numbers = [f for f in _fields(store, MOTOR_STATE) if f not in ("header",
                                                                          "sequence")]
            raws: list[list[bytes]] = [[] for _ in rotors]
            position: list[list[int]] = [[] for _ in rotors]
            batch_raws: list[list[tuple[int, bytes]]] = [[] for _ in rotors]
            for i, (conn, _, raw) in enumerate(reader.messages(connections=conns)):
                if conn.topic in topics:
                    k = topics[conn.topic]
                    raws[k].append(bytes(raw))
                    position[k].append(i)
                else:
                    batch_raws[batches[conn.topic]].append((i, bytes(raw)))
            decoded = [_decode_motor_states(store, r, numbers) for r in raws]
            for k, items in enumerate(batch_raws):
                if items:
                    decoded[k], position[k] = _with_batches(
                        store, decoded[k], position[k], items, numbers)
    except BagError:
        raise
    except Exception as exc:  # rosbags raises its own errors, OSError, KeyError...
        raise BagError(f"{path}: cannot read the bag: {exc}") from None
    return _align(decoded, position, rotors, numbers,
                  {rotors[k]: t for t, k in topics.items()})


#: The MotorState number fields and their motor-log column names.
COLUMN = {"current": "current", "angular_velocity": "omega", "angle": "angle",
          "voltage": "voltage"}


def _decode_motor_states(store, raws: list[bytes], numbers: list[str]):
    """(stamps [ns], sequences, numbers (n, len(numbers)), first frame_id) of MotorState
    CDR messages. Messages of one length share one layout (header, uint64, float64s,
    little-endian CDR): they are read as a numpy array at the offsets of that layout,
    after checking the offsets against rosbags' decoding of the group's first message;
    a group that fails the check is decoded message by message."""
    n = len(raws)
    stamps = np.empty(n, dtype=np.int64)
    sequence = np.empty(n, dtype=np.int64)
    values = np.empty((n, len(numbers)))
    if not n:
        return stamps, sequence, values, None
    lengths = np.fromiter((len(r) for r in raws), dtype=np.int64, count=n)
    for length in np.unique(lengths):
        idx = np.flatnonzero(lengths == length)
        first = store.deserialize_cdr(raws[idx[0]], MOTOR_STATE)
        block = np.frombuffer(b"".join(raws[i] for i in idx), dtype=np.uint8).reshape(
            len(idx), int(length))
        text = int(block[0, 12:16].view("<u4")[0])  # frame_id length with its NUL
        seq_at = 4 + -(-(12 + text) // 8) * 8       # uint64 aligned in the CDR body
        fast = (int(length) == seq_at + 8 * (1 + len(numbers))
                and np.all(block[:, 1] == 1))       # CDR little-endian everywhere
        if fast:
            sec = block[:, 4:8].copy().view("<i4")[:, 0].astype(np.int64)
            nsec = block[:, 8:12].copy().view("<u4")[:, 0].astype(np.int64)
            body = block[:, seq_at:].copy()
            seq = body[:, :8].view("<u8")[:, 0].astype(np.int64)
            nums = body[:, 8:].view("<f8")
            s = first.header.stamp
            fast = (sec[0] == s.sec and nsec[0] == s.nanosec and seq[0] == first.sequence
                    and all(nums[0, j] == getattr(first, f) or (
                        np.isnan(nums[0, j]) and np.isnan(getattr(first, f)))
                        for j, f in enumerate(numbers)))
        if fast:
            stamps[idx] = sec * NS_PER_S + nsec
            sequence[idx] = seq
            values[idx] = nums
            continue
        for i in idx:
            m = store.deserialize_cdr(raws[i], MOTOR_STATE)
            stamps[i] = m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec
            sequence[i] = m.sequence
            values[i] = [getattr(m, f) for f in numbers]
    frame = store.deserialize_cdr(raws[0], MOTOR_STATE).header.frame_id
    return stamps, sequence, values, frame


def _deserialize_padded(store, raw: bytes, msgtype: str):
    """rosbags' decoding of a CDR message that Fast CDR (rclpy's serialize_message, what
    a recorder stores) may have padded at its end to an 8-byte boundary (a message
    ending with an empty array: 4 bytes more than rosbags expects)."""
    try:
        return store.deserialize_cdr(raw, msgtype)
    except Exception:
        for cut in range(1, 8):
            try:
                return store.deserialize_cdr(raw[:-cut], msgtype)
            except Exception:  # noqa: S112, PERF203 - try the next shorter length
                continue
        raise


def _with_batches(store, decoded, position, items, numbers):
    """A rotor's per-sample ``decoded`` arrays and positions with the samples of its
    MotorStateBatch messages ``items`` ((position, CDR bytes)) appended."""
    stamps, sequence, values, frame = decoded
    add_stamps, add_seq, add_values, add_pos = [stamps], [sequence], [values], [position]
    for at, raw in items:
        m = _deserialize_padded(store, raw, MOTOR_STATE_BATCH)
        offsets = np.asarray(m.stamp_offset, dtype=np.int64)
        n = len(offsets)
        base = m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec
        cols = []
        for f in numbers:
            col = np.asarray(getattr(m, f, ()), dtype=float)
            if len(col) == 0 and f in ("angle", "voltage"):
                col = np.full(n, np.nan if f == "angle" else 0.0)
            if len(col) != n:
                raise BagError(f"a {MOTOR_STATE_BATCH} of {m.header.frame_id} has {n} stamp "
                               f"offsets but {len(col)} {f}")
            cols.append(col)
        add_stamps.append(base + offsets)
        add_seq.append(m.sequence + np.arange(n, dtype=np.int64))
        add_values.append(np.column_stack(cols) if cols else np.empty((n, 0)))
        add_pos.append([at] * n)
        frame = frame or m.header.frame_id
    return ((np.concatenate(add_stamps), np.concatenate(add_seq),
             np.concatenate(add_values), frame),
            [p for group in add_pos for p in group])


def _align(decoded, position, rotors, numbers, topics) -> MotorBag:
    """One row per stamp (in the order the stamps first appear), each rotor's sample in
    its row; a rotor's second sample with a stamp it had already is dropped."""
    rotor = np.concatenate([np.full(len(d[0]), k, dtype=np.int64)
                            for k, d in enumerate(decoded)])
    order = np.argsort(np.concatenate([np.asarray(p, dtype=np.int64) for p in position]),
                       kind="stable")  # bag order
    rotor = rotor[order]
    stamp = np.concatenate([d[0] for d in decoded])[order]
    sequence_all = np.concatenate([d[1] for d in decoded])[order]
    values = np.concatenate([d[2] for d in decoded])[order]
    n_msgs = len(stamp)
    # first sample of each (rotor, stamp): the others are duplicates
    _, first = np.unique(np.column_stack([stamp, rotor]), axis=0, return_index=True)
    keep = np.sort(first)
    duplicates = n_msgs - len(keep)
    unique, first_at, inverse = np.unique(stamp, return_index=True, return_inverse=True)
    by_appearance = np.argsort(first_at, kind="stable")
    row_of_unique = np.empty(len(unique), dtype=np.int64)
    row_of_unique[by_appearance] = np.arange(len(unique))
    row = row_of_unique[inverse.ravel()]
    n = len(unique)
    stamps = unique[by_appearance]
    sec, nsec = np.divmod(stamps, NS_PER_S)
    columns = {"time": sec.astype(float) + nsec.astype(float) * 1e-9}
    sequence, frame_id = {}, {}
    missing = 0
    for k, name in enumerate(rotors):
        mine = keep[rotor[keep] == k]
        seq = np.full(n, -1, dtype=np.int64)
        seq[row[mine]] = sequence_all[mine]
        for j, field_name in enumerate(numbers):
            col = np.full(n, np.nan)
            col[row[mine]] = values[mine, j]
            if field_name == "voltage":  # 0 is unknown, as the observer node reads it
                col[col == 0.0] = np.nan
            columns[f"{COLUMN.get(field_name, field_name)}_{k + 1}"] = col
        sequence[name] = seq
        frame_id[name] = decoded[k][3] or name
        missing += n - len(mine)
    return MotorBag(columns, stamps, sequence, frame_id, missing, duplicates, topics)


# ------------------------------------------------------------------------ writing
class BagWriter:
    """Messages into one bag file, ``.mcap`` (MCAP) or ``.db3`` (sqlite3), replaced if it
    exists. rosbags writes a rosbag2 directory; it is made next to ``path`` and its
    storage file moved to ``path`` on :meth:`close` (a single file that the bag tools
    open, ``ros2 bag play`` included), so an aborted run leaves no partial file.

    Use as a context manager; :meth:`write` takes a rosbags message object,
    :meth:`write_raw` its CDR bytes (as rclpy's ``serialize_message`` gives them)."""

    def __init__(self, path: str | Path, store=None):
        self.path = Path(path)
        if self.path.suffix not in STORAGE:
            raise BagError(f"{self.path}: a bag file is .mcap or .db3")
        self.store = store if store is not None else typestore()
        self._tmp: Path | None = None
        self._writer = None
        self._connections: dict[str, object] = {}

    def __enter__(self) -> BagWriter:
        from rosbags.rosbag2 import StoragePlugin, Writer

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._tmp = Path(tempfile.mkdtemp(prefix=".bag-", dir=self.path.parent))
        self._writer = Writer(self._tmp / self.path.stem, version=9,
                              storage_plugin=getattr(StoragePlugin,
                                                     STORAGE[self.path.suffix]))
        self._writer.open()
        return self

    def connection(self, topic: str, msgtype: str):
        """The connection of ``topic`` (added on first use)."""
        conn = self._connections.get(topic)
        if conn is None:
            conn = self._writer.add_connection(topic, msgtype, typestore=self.store)
            self._connections[topic] = conn
        return conn

    def write_raw(self, topic: str, msgtype: str, timestamp: int, data: bytes) -> None:
        """CDR bytes of one message, logged at ``timestamp`` [ns]."""
        self._writer.write(self.connection(topic, msgtype), int(timestamp), data)

    def write(self, topic: str, msgtype: str, timestamp: int, msg) -> None:
        self.write_raw(topic, msgtype, timestamp, self.store.serialize_cdr(msg, msgtype))

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is None:
                self._writer.close()
                written = self._tmp / self.path.stem / f"{self.path.stem}{self.path.suffix}"
                written.replace(self.path)
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)


def stamp(store, ns: int, frame_id: str):
    """A std_msgs/Header of the stamp ``ns`` [ns] and ``frame_id``."""
    sec, nanosec = divmod(int(ns), NS_PER_S)
    types = store.types
    return types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
        frame_id=frame_id)


def _fields(store, msgtype: str) -> list[str]:
    """The data fields of ``msgtype`` (no constants), in definition order."""
    return [f for f in store.types[msgtype].__dataclass_fields__
            if f != "__msgtype__" and not f.isupper()]


#: CDR (little-endian) numpy types of the primitive types a packed message may have.
_CDR_TYPES = {"float64": "<f8", "float32": "<f4", "int64": "<i8", "uint64": "<u8",
              "int32": "<i4", "uint32": "<u4", "int16": "<i2", "uint16": "<u2",
              "int8": "i1", "uint8": "u1", "bool": "u1"}


def _leaves(store, msgtype: str, prefix: tuple = ()):
    """(path, primitive type, count) of every leaf field of ``msgtype``, in order."""
    for name, (node, detail) in store.fielddefs[msgtype][1]:
        path = prefix + (name,)
        if node.name == "NAME":
            yield from _leaves(store, detail, path)
        elif node.name == "BASE":
            yield path, detail[0], 1
        elif node.name == "ARRAY" and detail[0][0].name == "BASE":
            yield path, detail[0][1][0], detail[1]
        else:
            raise TypeError(f"{msgtype}.{name}: no packed layout")


def _pack(store, msgtype: str, n: int, values: dict, strings: dict):
    """CDR bytes (n, length) of ``n`` messages of ``msgtype`` whose leaves are the arrays
    ``values[path]`` ((n,) or (n, count)) and the constant strings ``strings[path]``,
    laid out by the CDR rules (little-endian; each primitive aligned to its size, at
    most 8, from the start of the body); None if the type has other fields."""
    try:
        leaves = list(_leaves(store, msgtype))
    except TypeError:
        return None
    block_parts, offset = [], 0
    for path, kind, count in leaves:
        if kind == "string":
            text = strings[path].encode() + b"\0"
            offset += -offset % 4
            block_parts.append((offset, np.frombuffer(
                np.uint32(len(text)).astype("<u4").tobytes() + text, dtype=np.uint8)))
            offset += 4 + len(text)
            continue
        if kind not in _CDR_TYPES or path not in values:
            return None
        dtype = np.dtype(_CDR_TYPES[kind])
        offset += -offset % min(dtype.itemsize, 8)
        column = np.ascontiguousarray(np.asarray(values[path]).reshape(n, count), dtype=dtype)
        block_parts.append((offset, column.view(np.uint8).reshape(n, -1)))
        offset += dtype.itemsize * count
    block = np.zeros((n, 4 + offset), dtype=np.uint8)
    block[:, 1] = 1  # encapsulation: CDR little-endian
    for at, part in block_parts:
        block[:, 4 + at:4 + at + part.shape[-1]] = part
    return block


def _serialized(store, msgtype: str, keep: np.ndarray, values: dict, strings: dict, make
                ) -> list[bytes]:
    """The CDR bytes of the messages ``keep`` (row indices): packed with numpy when the
    packed bytes of the first and last message equal rosbags' serialisation of
    ``make(k)``, else each serialised by rosbags."""
    keep = np.asarray(keep, dtype=np.int64)
    if not len(keep):
        return []
    block = _pack(store, msgtype, len(keep), {p: np.asarray(v)[keep] for p, v in
                                              values.items()}, strings)
    if block is not None and all(
            block[j].tobytes() == bytes(store.serialize_cdr(make(int(keep[j])), msgtype))
            for j in {0, len(keep) - 1}):
        return [row.tobytes() for row in block]
    return [bytes(store.serialize_cdr(make(int(k)), msgtype)) for k in keep]


def write_estimate_bag(path: str | Path, stamps: np.ndarray, rotors: dict[str, dict],
                       wind: dict[str, np.ndarray], body_frame: str, namespace: str = "",
                       twist: bool = True, store=None) -> dict[str, int]:
    """The estimates as the nodes publish them, logged at their stamps: per rotor
    ``<namespace>/<rotor>/airflow`` (wind_msgs/RotorAirflow), ``<namespace>/wind``
    (wind_msgs/WindEstimate) and, with ``twist``, ``<namespace>/wind/twist``
    (geometry_msgs/TwistWithCovarianceStamped).

    ``rotors`` maps each rotor to its estimate arrays (named as the RotorAirflow
    fields) plus ``sequence`` (int array; a sample with a negative sequence had no
    input and is not written) and ``frame_id``; ``wind`` holds the arrays named as
    WindEstimate's fields (``velocity`` (n, 3), ``velocity_covariance`` (n, 9)).
    Returns the number of messages per topic."""
    store = store if store is not None else typestore()
    types = store.types
    vector3 = types["geometry_msgs/msg/Vector3"]
    stamps = np.asarray(stamps, dtype=np.int64)
    n = len(stamps)
    sec, nanosec = np.divmod(stamps, NS_PER_S)
    header = {("header", "stamp", "sec"): sec, ("header", "stamp", "nanosec"): nanosec}

    def head(k, frame):
        return stamp(store, int(stamps[k]), frame)

    topics: list[tuple[str, str, np.ndarray, list[bytes]]] = []  # (topic, type, rows, raw)
    airflow_fields = [f for f in _fields(store, ROTOR_AIRFLOW)
                      if f not in ("header", "sequence")]
    for rotor, est in rotors.items():  # as the observers publish
        cols = {f: np.asarray(est[f]) for f in airflow_fields}
        seq = np.asarray(est["sequence"], dtype=np.int64)
        keep = np.flatnonzero(seq >= 0)

        def make(k, _c=cols, _s=seq, _f=est["frame_id"]):
            return types[ROTOR_AIRFLOW](header=head(k, _f), sequence=int(_s[k]),
                                        **{f: c[k].item() for f, c in _c.items()})

        values = {**header, ("sequence",): seq, **{(f,): c for f, c in cols.items()}}
        topics.append((topic_name(namespace, f"{rotor}/airflow"), ROTOR_AIRFLOW, keep,
                       _serialized(store, ROTOR_AIRFLOW, keep, values,
                                   {("header", "frame_id"): est["frame_id"]}, make)))
    velocity = np.asarray(wind["velocity"], dtype=float).reshape(n, 3)
    covariance = np.ascontiguousarray(wind["velocity_covariance"], dtype=float).reshape(n, 9)
    wind_fields = [f for f in _fields(store, WIND_ESTIMATE)
                   if f not in ("header", "velocity", "velocity_covariance")]
    frame = {("header", "frame_id"): body_frame}
    every = np.arange(n)

    def make_wind(k):
        return types[WIND_ESTIMATE](
            header=head(k, body_frame), velocity=vector3(*velocity[k].tolist()),
            velocity_covariance=covariance[k].copy(),
            **{f: np.asarray(wind[f])[k].item() for f in wind_fields})

    values = {**header, **{(f,): np.asarray(wind[f]) for f in wind_fields},
              **{("velocity", c): velocity[:, j] for j, c in enumerate("xyz")},
              ("velocity_covariance",): covariance}
    topics.append((topic_name(namespace, "wind"), WIND_ESTIMATE, every,
                   _serialized(store, WIND_ESTIMATE, every, values, frame, make_wind)))
    if twist:  # as the fusion publishes
        full = np.zeros((n, 36))
        for i in range(3):
            full[:, 6 * i:6 * i + 3] = covariance[:, 3 * i:3 * i + 3]
            full[:, 7 * (i + 3)] = UNOBSERVED_VARIANCE
        zero = np.zeros(n)

        def make_twist(k):
            return types[TWIST](header=head(k, body_frame), twist=types[
                "geometry_msgs/msg/TwistWithCovariance"](twist=types["geometry_msgs/msg/Twist"](
                    linear=vector3(*velocity[k].tolist()), angular=vector3(0.0, 0.0, 0.0)),
                    covariance=np.array(twist_covariance(covariance[k]))))

        values = {**header, ("twist", "covariance"): full,
                  **{("twist", "twist", "linear", c): velocity[:, j]
                     for j, c in enumerate("xyz")},
                  **{("twist", "twist", "angular", c): zero for c in "xyz"}}
        topics.append((topic_name(namespace, "wind/twist"), TWIST, every,
                       _serialized(store, TWIST, every, values, frame, make_twist)))
    # interleaved by sample, in the order the nodes publish them
    order = sorted((int(k), t) for t, (_, _, rows, _) in enumerate(topics) for k in rows)
    position = [0] * len(topics)
    with BagWriter(path, store) as bag:
        for name, msgtype, _, _ in topics:
            bag.connection(name, msgtype)
        for k, t in order:
            name, msgtype, _, raw = topics[t]
            bag.write_raw(name, msgtype, int(stamps[k]), raw[position[t]])
            position[t] += 1
    return {name: len(raw) for name, _, _, raw in topics}

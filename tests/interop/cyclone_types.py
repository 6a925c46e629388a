"""ROS 2 message types declared for a plain Cyclone DDS peer (no ROS on that side).

ROS 2 maps `pkg/msg/Name` to the DDS type `pkg::msg::dds_::Name_` and the topic `/a/b` to the
DDS topic `rt/a/b`; the fields are the .msg fields in order, with `float64[36]` as a fixed
array and `string` as an unbounded string. Only what the suite reads is declared.
"""
import types
from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import array, float64, int32, uint32


@dataclass
@final
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
@final
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
@final
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
@final
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
@final
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
@final
class PoseWithCovariance(IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovariance_"):
    pose: Pose = field(default_factory=Pose)
    covariance: array[float64, 36] = field(default_factory=lambda: [0.0] * 36)


@dataclass
@final
class PoseWithCovarianceStamped(
    IdlStruct, typename="geometry_msgs::msg::dds_::PoseWithCovarianceStamped_"
):
    header: Header = field(default_factory=Header)
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)


def cyclone_uri_loopback() -> str:
    """CYCLONEDDS_URI for a loopback-only participant that finds its peers by unicast.

    `lo` has no MULTICAST flag in a fresh network namespace, so discovery is unicast to the
    well-known ports of participant indices 0..MaxAutoParticipantIndex on 127.0.0.1 (the
    RTPS port mapping every DDS implementation uses, so Fast DDS and RustDDS peers answer).
    """
    return (
        "<CycloneDDS><Domain id='any'>"
        "<General><Interfaces><NetworkInterface name='lo'/></Interfaces>"
        "<AllowMulticast>false</AllowMulticast></General>"
        "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
        "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>"
        "<Peers><Peer address='127.0.0.1'/></Peers></Discovery>"
        "</Domain></CycloneDDS>"
    )


@dataclass
@final
class TruncatedDetections(IdlStruct, typename="mrpt_msgs::msg::dds_::ObservationRangeBearing_"):
    """Hostile: the DDS type name of mrpt_msgs/ObservationRangeBearing with only a header, so
    the payload ends where the sensor pose should start (undecodable as the real type)."""
    header: Header = field(default_factory=Header)


def random_bytes_type(typename):
    """Hostile: an IDL struct with the DDS type name `typename` and a single
    `sequence<uint8>` field. A reader of the real type decodes the sequence's length as
    its first 4 bytes and the random payload as the rest of its fields."""
    from cyclonedds.idl.types import sequence, uint8

    def body(ns):
        ns["__annotations__"] = {"payload": sequence[uint8]}

    cls = types.new_class("RandomBytes", (IdlStruct,), {"typename": typename}, body)
    return final(dataclass(cls))

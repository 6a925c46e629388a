//! `visualization_msgs`: RViz [`Marker`] and [`MarkerArray`] (Jazzy/Kilted layout, with
//! textures and embedded meshes).

use serde::{Deserialize, Serialize};

use crate::{
    builtin_interfaces::Duration,
    geometry_msgs::{Point, Pose, Vector3},
    ros_message::ros_message,
    sensor_msgs::CompressedImage,
    std_msgs::{ColorRGBA, Header},
};

/// `visualization_msgs/msg/UVCoordinate`: texture coordinate of a mesh vertex.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UVCoordinate {
    /// u, in `[0, 1]`.
    pub u: f32,
    /// v, in `[0, 1]`.
    pub v: f32,
}
ros_message!(UVCoordinate, "visualization_msgs", "UVCoordinate");

/// `visualization_msgs/msg/MeshFile`: a mesh file sent inline.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MeshFile {
    /// File name; its extension tells the format.
    pub filename: String,
    /// File contents.
    pub data: Vec<u8>,
}
ros_message!(MeshFile, "visualization_msgs", "MeshFile");

/// `visualization_msgs/msg/Marker`: one shape for RViz. Shape in `type_`, verb in `action`
/// (see the associated constants).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Marker {
    /// Stamp and frame of `pose`.
    pub header: Header,
    /// Namespace; with `id`, identifies the marker.
    pub ns: String,
    /// Id, unique within `ns`.
    pub id: i32,
    /// Shape: [`Marker::ARROW`] … [`Marker::ARROW_STRIP`] (field `type` in ROS).
    #[serde(rename = "type")]
    pub type_: i32,
    /// [`Marker::ADD`] (= [`Marker::MODIFY`]), [`Marker::DELETE`] or [`Marker::DELETEALL`].
    pub action: i32,
    /// Pose of the marker in `header.frame_id`.
    pub pose: Pose,
    /// Size (m); 1 is 1 m.
    pub scale: Vector3,
    /// Colour, when `colors` is empty.
    pub color: ColorRGBA,
    /// How long the marker stays; zero is forever.
    pub lifetime: Duration,
    /// Re-transform the marker into its frame at every update.
    pub frame_locked: bool,
    /// Points of list/strip shapes.
    pub points: Vec<Point>,
    /// Per-point colours (same length as `points`, or empty).
    pub colors: Vec<ColorRGBA>,
    /// Texture URI for `TRIANGLE_LIST` (or an `embedded://` name for `texture`).
    pub texture_resource: String,
    /// Embedded texture image.
    pub texture: CompressedImage,
    /// Per-point texture coordinates.
    pub uv_coordinates: Vec<UVCoordinate>,
    /// Text of `TEXT_VIEW_FACING`.
    pub text: String,
    /// Mesh URI of `MESH_RESOURCE`.
    pub mesh_resource: String,
    /// Inline mesh of `MESH_RESOURCE`.
    pub mesh_file: MeshFile,
    /// Use the mesh's own materials.
    pub mesh_use_embedded_materials: bool,
}
ros_message!(Marker, "visualization_msgs", "Marker");

impl Marker {
    /// Shape: arrow.
    pub const ARROW: i32 = 0;
    /// Shape: cube.
    pub const CUBE: i32 = 1;
    /// Shape: sphere (ellipsoid with `scale`).
    pub const SPHERE: i32 = 2;
    /// Shape: cylinder.
    pub const CYLINDER: i32 = 3;
    /// Shape: line through `points`.
    pub const LINE_STRIP: i32 = 4;
    /// Shape: one segment per pair of `points`.
    pub const LINE_LIST: i32 = 5;
    /// Shape: a cube at each of `points`.
    pub const CUBE_LIST: i32 = 6;
    /// Shape: a sphere at each of `points`.
    pub const SPHERE_LIST: i32 = 7;
    /// Shape: a square point at each of `points`.
    pub const POINTS: i32 = 8;
    /// Shape: `text`, facing the camera.
    pub const TEXT_VIEW_FACING: i32 = 9;
    /// Shape: mesh from `mesh_resource` or `mesh_file`.
    pub const MESH_RESOURCE: i32 = 10;
    /// Shape: one triangle per three `points`.
    pub const TRIANGLE_LIST: i32 = 11;
    /// Shape: arrows tip to tail through `points`.
    pub const ARROW_STRIP: i32 = 12;

    /// Action: add or replace.
    pub const ADD: i32 = 0;
    /// Action: same as [`Marker::ADD`].
    pub const MODIFY: i32 = 0;
    /// Action: delete the marker `(ns, id)`.
    pub const DELETE: i32 = 2;
    /// Action: delete all markers (of `ns`, if not empty).
    pub const DELETEALL: i32 = 3;
}

/// `visualization_msgs/msg/MarkerArray`: several markers at once.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MarkerArray {
    /// The markers.
    pub markers: Vec<Marker>,
}
ros_message!(MarkerArray, "visualization_msgs", "MarkerArray");

//! `rcl_interfaces`: parameters and the parameter services (`~/list_parameters`,
//! `~/get_parameters`, `~/get_parameter_types`, `~/describe_parameters`,
//! `~/set_parameters`, `~/set_parameters_atomically`) and `/parameter_events`, as rclpy's
//! parameter client and `ros2 param` use them.
//!
//! ros2-client has its own copies of these types (`ros2_client::rcl_interfaces`,
//! `ros2_client::parameters::raw`), without equality, defaults or ROS type names; these are
//! the ones the conformance test checks against rclpy's bytes (and it checks ros2-client's
//! `ParameterEvent`, which ros2-client publishes itself, against the same vector).

use serde::{Deserialize, Serialize};

use crate::builtin_interfaces::Time;
use crate::ros_message::{ros_message, RosService};

/// The `PARAMETER_*` constants of `rcl_interfaces/msg/ParameterType`.
pub mod parameter_type {
    /// No value (an unknown or deleted parameter).
    pub const NOT_SET: u8 = 0;
    /// `bool`.
    pub const BOOL: u8 = 1;
    /// `int64`.
    pub const INTEGER: u8 = 2;
    /// `float64`.
    pub const DOUBLE: u8 = 3;
    /// `string`.
    pub const STRING: u8 = 4;
    /// `byte[]`.
    pub const BYTE_ARRAY: u8 = 5;
    /// `bool[]`.
    pub const BOOL_ARRAY: u8 = 6;
    /// `int64[]`.
    pub const INTEGER_ARRAY: u8 = 7;
    /// `float64[]`.
    pub const DOUBLE_ARRAY: u8 = 8;
    /// `string[]`.
    pub const STRING_ARRAY: u8 = 9;
}

/// `rcl_interfaces/msg/ParameterValue`: the type tag and one field per type (only the one
/// `type` names is meaningful).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ParameterValue {
    /// One of [`parameter_type`].
    pub r#type: u8,
    /// `BOOL`.
    pub bool_value: bool,
    /// `INTEGER`.
    pub integer_value: i64,
    /// `DOUBLE`.
    pub double_value: f64,
    /// `STRING`.
    pub string_value: String,
    /// `BYTE_ARRAY`.
    pub byte_array_value: Vec<u8>,
    /// `BOOL_ARRAY`.
    pub bool_array_value: Vec<bool>,
    /// `INTEGER_ARRAY`.
    pub integer_array_value: Vec<i64>,
    /// `DOUBLE_ARRAY`.
    pub double_array_value: Vec<f64>,
    /// `STRING_ARRAY`.
    pub string_array_value: Vec<String>,
}
ros_message!(ParameterValue, "rcl_interfaces", "ParameterValue");

impl From<ros2_client::ParameterValue> for ParameterValue {
    fn from(v: ros2_client::ParameterValue) -> ParameterValue {
        use parameter_type as T;
        use ros2_client::ParameterValue as P;
        let mut r = ParameterValue::default();
        match v {
            P::NotSet => {}
            P::Boolean(b) => (r.r#type, r.bool_value) = (T::BOOL, b),
            P::Integer(i) => (r.r#type, r.integer_value) = (T::INTEGER, i),
            P::Double(d) => (r.r#type, r.double_value) = (T::DOUBLE, d),
            P::String(s) => (r.r#type, r.string_value) = (T::STRING, s),
            P::ByteArray(a) => (r.r#type, r.byte_array_value) = (T::BYTE_ARRAY, a),
            P::BooleanArray(a) => (r.r#type, r.bool_array_value) = (T::BOOL_ARRAY, a),
            P::IntegerArray(a) => (r.r#type, r.integer_array_value) = (T::INTEGER_ARRAY, a),
            P::DoubleArray(a) => (r.r#type, r.double_array_value) = (T::DOUBLE_ARRAY, a),
            P::StringArray(a) => (r.r#type, r.string_array_value) = (T::STRING_ARRAY, a),
        }
        r
    }
}

impl From<ParameterValue> for ros2_client::ParameterValue {
    /// An unknown type tag is `NotSet`, as rclcpp reads it.
    fn from(v: ParameterValue) -> ros2_client::ParameterValue {
        use parameter_type as T;
        use ros2_client::ParameterValue as P;
        match v.r#type {
            T::BOOL => P::Boolean(v.bool_value),
            T::INTEGER => P::Integer(v.integer_value),
            T::DOUBLE => P::Double(v.double_value),
            T::STRING => P::String(v.string_value),
            T::BYTE_ARRAY => P::ByteArray(v.byte_array_value),
            T::BOOL_ARRAY => P::BooleanArray(v.bool_array_value),
            T::INTEGER_ARRAY => P::IntegerArray(v.integer_array_value),
            T::DOUBLE_ARRAY => P::DoubleArray(v.double_array_value),
            T::STRING_ARRAY => P::StringArray(v.string_array_value),
            _ => P::NotSet,
        }
    }
}

/// `rcl_interfaces/msg/Parameter`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Parameter {
    /// Its name (dotted).
    pub name: String,
    /// Its value.
    pub value: ParameterValue,
}
ros_message!(Parameter, "rcl_interfaces", "Parameter");

/// `rcl_interfaces/msg/FloatingPointRange` (inclusive; `step` 0: any value).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FloatingPointRange {
    /// Lowest value.
    pub from_value: f64,
    /// Highest value.
    pub to_value: f64,
    /// Step from `from_value`, 0 for none.
    pub step: f64,
}
ros_message!(FloatingPointRange, "rcl_interfaces", "FloatingPointRange");

/// `rcl_interfaces/msg/IntegerRange` (inclusive; `step` 0: any value).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct IntegerRange {
    /// Lowest value.
    pub from_value: i64,
    /// Highest value.
    pub to_value: i64,
    /// Step from `from_value`, 0 for none.
    pub step: u64,
}
ros_message!(IntegerRange, "rcl_interfaces", "IntegerRange");

/// `rcl_interfaces/msg/ParameterDescriptor` (the ranges are bounded sequences of at most
/// one element; their bound is not on the wire).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ParameterDescriptor {
    /// The parameter's name.
    pub name: String,
    /// One of [`parameter_type`].
    pub r#type: u8,
    /// What it does.
    pub description: String,
    /// Constraints in words.
    pub additional_constraints: String,
    /// Whether it can change after start.
    pub read_only: bool,
    /// Whether it may change type.
    pub dynamic_typing: bool,
    /// Range of a `DOUBLE` parameter (at most one).
    pub floating_point_range: Vec<FloatingPointRange>,
    /// Range of an `INTEGER` parameter (at most one).
    pub integer_range: Vec<IntegerRange>,
}
ros_message!(ParameterDescriptor, "rcl_interfaces", "ParameterDescriptor");

/// `rcl_interfaces/msg/SetParametersResult`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct SetParametersResult {
    /// Whether the change was taken.
    pub successful: bool,
    /// Why not (empty on success).
    pub reason: String,
}
ros_message!(SetParametersResult, "rcl_interfaces", "SetParametersResult");

/// `rcl_interfaces/msg/ParameterEvent` (on `/parameter_events`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ParameterEvent {
    /// When the change happened.
    pub stamp: Time,
    /// Fully qualified name of the node.
    pub node: String,
    /// Parameters declared.
    pub new_parameters: Vec<Parameter>,
    /// Parameters whose value changed.
    pub changed_parameters: Vec<Parameter>,
    /// Parameters undeclared.
    pub deleted_parameters: Vec<Parameter>,
}
ros_message!(ParameterEvent, "rcl_interfaces", "ParameterEvent");

/// `rcl_interfaces/msg/ListParametersResult`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ListParametersResult {
    /// The names listed.
    pub names: Vec<String>,
    /// The prefixes (up to the last dot) of those names.
    pub prefixes: Vec<String>,
}
ros_message!(
    ListParametersResult,
    "rcl_interfaces",
    "ListParametersResult"
);

/// `rcl_interfaces/srv/ListParameters` request.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ListParametersRequest {
    /// Only names under these prefixes (all when empty).
    pub prefixes: Vec<String>,
    /// Levels below a prefix (0: any, `DEPTH_RECURSIVE`).
    pub depth: u64,
}
ros_message!(
    ListParametersRequest,
    "rcl_interfaces",
    "ListParameters_Request",
    "srv"
);

/// `rcl_interfaces/srv/ListParameters` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ListParametersResponse {
    /// The names.
    pub result: ListParametersResult,
}
ros_message!(
    ListParametersResponse,
    "rcl_interfaces",
    "ListParameters_Response",
    "srv"
);

/// A request that is a list of names (`GetParameters`, `GetParameterTypes`,
/// `DescribeParameters`).
macro_rules! names_request {
    ($ty:ident, $name:literal, $wire:literal) => {
        #[doc = concat!("`rcl_interfaces/srv/", $name, "` request.")]
        #[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
        pub struct $ty {
            /// The parameters asked about.
            pub names: Vec<String>,
        }
        ros_message!($ty, "rcl_interfaces", $wire, "srv");
    };
}

names_request!(
    GetParametersRequest,
    "GetParameters",
    "GetParameters_Request"
);
names_request!(
    GetParameterTypesRequest,
    "GetParameterTypes",
    "GetParameterTypes_Request"
);
names_request!(
    DescribeParametersRequest,
    "DescribeParameters",
    "DescribeParameters_Request"
);

/// `rcl_interfaces/srv/GetParameters` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetParametersResponse {
    /// One per name asked (`NOT_SET` for an unknown one).
    pub values: Vec<ParameterValue>,
}
ros_message!(
    GetParametersResponse,
    "rcl_interfaces",
    "GetParameters_Response",
    "srv"
);

/// `rcl_interfaces/srv/GetParameterTypes` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GetParameterTypesResponse {
    /// One of [`parameter_type`] per name asked.
    pub types: Vec<u8>,
}
ros_message!(
    GetParameterTypesResponse,
    "rcl_interfaces",
    "GetParameterTypes_Response",
    "srv"
);

/// `rcl_interfaces/srv/DescribeParameters` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DescribeParametersResponse {
    /// One per name asked.
    pub descriptors: Vec<ParameterDescriptor>,
}
ros_message!(
    DescribeParametersResponse,
    "rcl_interfaces",
    "DescribeParameters_Response",
    "srv"
);

/// `rcl_interfaces/srv/SetParameters` request.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SetParametersRequest {
    /// The changes, each taken or refused on its own.
    pub parameters: Vec<Parameter>,
}
ros_message!(
    SetParametersRequest,
    "rcl_interfaces",
    "SetParameters_Request",
    "srv"
);

/// `rcl_interfaces/srv/SetParameters` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct SetParametersResponse {
    /// One per change.
    pub results: Vec<SetParametersResult>,
}
ros_message!(
    SetParametersResponse,
    "rcl_interfaces",
    "SetParameters_Response",
    "srv"
);

/// `rcl_interfaces/srv/SetParametersAtomically` request.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SetParametersAtomicallyRequest {
    /// The changes, all taken or none.
    pub parameters: Vec<Parameter>,
}
ros_message!(
    SetParametersAtomicallyRequest,
    "rcl_interfaces",
    "SetParametersAtomically_Request",
    "srv"
);

/// `rcl_interfaces/srv/SetParametersAtomically` response.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct SetParametersAtomicallyResponse {
    /// One for all the changes.
    pub result: SetParametersResult,
}
ros_message!(
    SetParametersAtomicallyResponse,
    "rcl_interfaces",
    "SetParametersAtomically_Response",
    "srv"
);

macro_rules! service {
    ($ty:ident, $name:literal, $req:ident, $resp:ident) => {
        #[doc = concat!("`rcl_interfaces/srv/", $name, "`.")]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $ty;

        impl RosService for $ty {
            const PACKAGE: &'static str = "rcl_interfaces";
            const NAME: &'static str = $name;
            type Request = $req;
            type Response = $resp;
        }
    };
}

service!(
    ListParameters,
    "ListParameters",
    ListParametersRequest,
    ListParametersResponse
);
service!(
    GetParameters,
    "GetParameters",
    GetParametersRequest,
    GetParametersResponse
);
service!(
    GetParameterTypes,
    "GetParameterTypes",
    GetParameterTypesRequest,
    GetParameterTypesResponse
);
service!(
    DescribeParameters,
    "DescribeParameters",
    DescribeParametersRequest,
    DescribeParametersResponse
);
service!(
    SetParameters,
    "SetParameters",
    SetParametersRequest,
    SetParametersResponse
);
service!(
    SetParametersAtomically,
    "SetParametersAtomically",
    SetParametersAtomicallyRequest,
    SetParametersAtomicallyResponse
);

//! [`SaveMap`] and [`LoadMap`]: write the map to a file, or replace it with one
//! (`msgs/srv/SaveMap.srv`, `msgs/srv/LoadMap.srv`).

use serde::{Deserialize, Serialize};

use crate::ros_message::{ros_message, RosService};

macro_rules! file_service {
    ($srv:ident, $name:literal, $req:ident, $resp:ident, $wreq:literal, $wresp:literal) => {
        #[doc = concat!("`ekf_slam_msgs/srv/", $name, "` request.")]
        #[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
        pub struct $req {
            /// Path of the map file.
            pub filename: String,
        }
        ros_message!($req, "ekf_slam_msgs", $wreq, "srv");

        #[doc = concat!("`ekf_slam_msgs/srv/", $name, "` response.")]
        #[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
        pub struct $resp {
            /// Whether it was done.
            pub success: bool,
            /// What was done, or why not.
            pub message: String,
        }
        ros_message!($resp, "ekf_slam_msgs", $wresp, "srv");

        #[doc = concat!("`ekf_slam_msgs/srv/", $name, "`.")]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $srv;

        impl RosService for $srv {
            const PACKAGE: &'static str = "ekf_slam_msgs";
            const NAME: &'static str = $name;
            type Request = $req;
            type Response = $resp;
        }
    };
}

file_service!(
    SaveMap,
    "SaveMap",
    SaveMapRequest,
    SaveMapResponse,
    "SaveMap_Request",
    "SaveMap_Response"
);
file_service!(
    LoadMap,
    "LoadMap",
    LoadMapRequest,
    LoadMapResponse,
    "LoadMap_Request",
    "LoadMap_Response"
);

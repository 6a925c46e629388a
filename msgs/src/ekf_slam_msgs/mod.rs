//! `ekf_slam_msgs`: this project's own interfaces (`msgs/msg/*.msg`): the filter's joint
//! state [`SlamState`], the evaluator's metrics [`EvaluationState`] and the data
//! association of each scan [`Associations`], the per-detection details of each scan
//! update [`UpdateDetails`]; and the service [`SetPose`]
//! (`msgs/srv/SetPose.srv`).

mod associations;
mod evaluation_state;
mod map_services;
mod set_pose;
mod slam_state;
mod update_details;

pub use associations::Associations;
pub use evaluation_state::EvaluationState;
pub use map_services::{
    LoadMap, LoadMapRequest, LoadMapResponse, SaveMap, SaveMapRequest, SaveMapResponse,
};
pub use set_pose::{SetPose, SetPoseRequest, SetPoseResponse};
pub use slam_state::{SlamState, SlamStateError};
pub use update_details::UpdateDetails;

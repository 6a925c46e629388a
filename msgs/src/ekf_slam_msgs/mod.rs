//! `ekf_slam_msgs`: this project's own interfaces (`msgs/msg/*.msg`): the filter's joint
//! state [`SlamState`] and the evaluator's metrics [`EvaluationState`].

mod evaluation_state;
mod slam_state;

pub use evaluation_state::EvaluationState;
pub use slam_state::{SlamState, SlamStateError};

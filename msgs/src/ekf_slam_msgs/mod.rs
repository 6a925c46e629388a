//! `ekf_slam_msgs`: this project's own interfaces (`msgs/msg/*.msg`): the filter's joint
//! state [`SlamState`], the evaluator's metrics [`EvaluationState`] and the data
//! association of each scan [`Associations`].

mod associations;
mod evaluation_state;
mod slam_state;

pub use associations::Associations;
pub use evaluation_state::EvaluationState;
pub use slam_state::{SlamState, SlamStateError};

//! The message types a bag topic can be recorded from or played to over DDS: every type
//! the nodes publish. A topic of another type is refused by name (subscribing needs the
//! type to decode the sample).

use msgs::ekf_slam_msgs::{Associations, EvaluationState, SlamState, UpdateDetails};
use msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped};
use msgs::mrpt_msgs::ObservationRangeBearing;
use msgs::nav_msgs::{Odometry, Path};
use msgs::rosgraph_msgs::Clock;
use msgs::tf2_msgs::TFMessage;
use msgs::visualization_msgs::MarkerArray;
use msgs::RosMessage;
use serde::{de::DeserializeOwned, Serialize};

/// Something done with one message type, chosen by its ROS type name at run time.
pub trait TypeVisitor {
    /// What it gives.
    type Output;
    /// Does it for type `M`.
    fn visit<M>(self) -> Self::Output
    where
        M: RosMessage + Serialize + DeserializeOwned + Send + Sync + 'static;
}

/// Runs `visitor` for the type named `type_name` (`pkg/msg/Name`); `None` if that type is
/// not one of ours.
pub fn with_type<V: TypeVisitor>(type_name: &str, visitor: V) -> Option<V::Output> {
    macro_rules! dispatch {
        ($($t:ty),* $(,)?) => {
            $(
                if type_name == <$t as RosMessage>::ros_type_name() {
                    return Some(visitor.visit::<$t>());
                }
            )*
        };
    }
    dispatch!(
        Odometry,
        ObservationRangeBearing,
        PoseStamped,
        PoseWithCovarianceStamped,
        Path,
        MarkerArray,
        TFMessage,
        Clock,
        SlamState,
        Associations,
        UpdateDetails,
        EvaluationState,
    );
    None
}

/// Whether [`with_type`] knows `type_name`.
pub fn supported(type_name: &str) -> bool {
    struct Probe;
    impl TypeVisitor for Probe {
        type Output = ();
        fn visit<M>(self)
        where
            M: RosMessage + Serialize + DeserializeOwned + Send + Sync + 'static,
        {
        }
    }
    with_type(type_name, Probe).is_some()
}

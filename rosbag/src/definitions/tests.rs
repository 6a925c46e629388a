use super::*;

fn delimited(name: &str) -> String {
    format!("\n{DELIMITER}MSG: {name}\n")
}

#[test]
fn type_names_in_both_spellings() {
    assert_eq!(
        split_type_name("nav_msgs/msg/Odometry"),
        Some(("nav_msgs", "Odometry"))
    );
    assert_eq!(
        split_type_name("std_msgs/Header"),
        Some(("std_msgs", "Header"))
    );
    for bad in ["Odometry", "a/srv/B", "a/msg/B/c", "a//B", "a b/C", ""] {
        assert_eq!(split_type_name(bad), None, "{bad:?}");
    }
    assert_eq!(
        normalize_type_name("std_msgs/Header").as_deref(),
        Some("std_msgs/msg/Header")
    );
    assert_eq!(definition("std_msgs/msg/Header").unwrap().name, "Header");
    assert!(definition("std_msgs/msg/String").is_none());
}

#[test]
fn every_definition_is_complete_and_unique() {
    let mut names = BTreeSet::new();
    for d in DEFINITIONS {
        assert!(names.insert(d.type_name()), "{} twice", d.type_name());
        assert!(!d.text.trim().is_empty(), "{} is empty", d.type_name());
        // Every dependency is carried, so every schema can be assembled.
        full_text(&d.type_name()).unwrap_or_else(|e| panic!("{}: {e}", d.type_name()));
    }
}

#[test]
fn every_project_interface_is_carried() {
    // A new msgs/msg/*.msg must be added to DEFINITIONS, or bags could not record it.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../msgs/msg");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        let def = definition(&format!("ekf_slam_msgs/{name}"))
            .unwrap_or_else(|| panic!("msgs/msg/{name}.msg is not in DEFINITIONS"));
        assert_eq!(def.text, std::fs::read_to_string(&path).unwrap());
    }
}

#[test]
fn every_msgs_type_is_carried() {
    use msgs::RosMessage;
    macro_rules! carried {
        ($($ty:ty),* $(,)?) => {
            $(assert!(
                definition(&<$ty>::ros_type_name()).is_some(),
                "{}", <$ty>::ros_type_name()
            );)*
        };
    }
    use msgs::{
        builtin_interfaces::*, diagnostic_msgs::*, ekf_slam_msgs::*, geometry_msgs::*,
        mrpt_msgs::*, nav_msgs::*, rosgraph_msgs::*, sensor_msgs::*, std_msgs::*, tf2_msgs::*,
        visualization_msgs::*,
    };
    carried!(
        Time,
        Duration,
        Header,
        ColorRGBA,
        Point,
        Vector3,
        Quaternion,
        Pose,
        PoseStamped,
        PoseWithCovariance,
        PoseWithCovarianceStamped,
        Twist,
        TwistWithCovariance,
        Transform,
        TransformStamped,
        Odometry,
        Path,
        CompressedImage,
        Marker,
        MarkerArray,
        UVCoordinate,
        MeshFile,
        TFMessage,
        Clock,
        DiagnosticArray,
        DiagnosticStatus,
        KeyValue,
        ObservationRangeBearing,
        SingleRangeBearingObservation,
        SlamState,
        EvaluationState,
        Associations,
        UpdateDetails,
    );
}

#[test]
fn dependencies_as_rosbag2_finds_them() {
    let marker = definition("visualization_msgs/Marker").unwrap();
    let deps: Vec<String> = dependencies(marker.text, "visualization_msgs")
        .into_iter()
        .collect();
    assert_eq!(
        deps,
        [
            "builtin_interfaces/Duration",
            "geometry_msgs/Point",
            "geometry_msgs/Pose",
            "geometry_msgs/Vector3",
            "sensor_msgs/CompressedImage",
            "std_msgs/ColorRGBA",
            "std_msgs/Header",
            // same-package types, qualified with the package
            "visualization_msgs/MeshFile",
            "visualization_msgs/UVCoordinate",
        ]
    );
}

#[test]
fn full_text_layout_of_odometry() {
    // Sorted dependencies, depth first, each once, at its first use.
    let text = full_text("nav_msgs/msg/Odometry").unwrap();
    let def = |t: &str| definition(t).unwrap().text;
    let expected = [
        def("nav_msgs/Odometry").to_string(),
        delimited("geometry_msgs/PoseWithCovariance"),
        def("geometry_msgs/PoseWithCovariance").into(),
        delimited("geometry_msgs/Pose"),
        def("geometry_msgs/Pose").into(),
        delimited("geometry_msgs/Point"),
        def("geometry_msgs/Point").into(),
        delimited("geometry_msgs/Quaternion"),
        def("geometry_msgs/Quaternion").into(),
        delimited("geometry_msgs/TwistWithCovariance"),
        def("geometry_msgs/TwistWithCovariance").into(),
        delimited("geometry_msgs/Twist"),
        def("geometry_msgs/Twist").into(),
        delimited("geometry_msgs/Vector3"),
        def("geometry_msgs/Vector3").into(),
        delimited("std_msgs/Header"),
        def("std_msgs/Header").into(),
        delimited("builtin_interfaces/Time"),
        def("builtin_interfaces/Time").into(),
    ]
    .concat();
    assert_eq!(text, expected);
    assert!(text.starts_with(def("nav_msgs/Odometry")));
}

#[test]
fn full_text_of_a_type_without_dependencies_is_its_file() {
    assert_eq!(
        full_text("geometry_msgs/msg/Point").unwrap(),
        definition("geometry_msgs/Point").unwrap().text
    );
    assert!(matches!(
        full_text("std_msgs/msg/String"),
        Err(BagError::UnknownType(_))
    ));
}

#[test]
fn parses_fields_constants_arrays_and_bounds() {
    let text = "# comment\n\
                uint8 A=1 # constant\n\
                int32 B = 2\n\
                float64[36] covariance\n\
                string<=8[<=3] names\n\
                Foo[] foos  # nested\n\
                float64 w 1\n\
                \n\
                not_a_field\n";
    let lines: Vec<Line<'_>> = parse_lines(text).collect();
    let view: Vec<_> = lines
        .iter()
        .map(|l| (l.base, l.string_bound, l.repeat, l.name, l.constant))
        .collect();
    assert_eq!(
        view,
        [
            ("uint8", None, Repeat::Single, "A", true),
            ("int32", None, Repeat::Single, "B", true),
            ("float64", None, Repeat::Fixed(36), "covariance", false),
            ("string", Some(8), Repeat::Bounded(3), "names", false),
            ("Foo", None, Repeat::Unbounded, "foos", false),
            ("float64", None, Repeat::Single, "w", false),
        ]
    );
    assert_eq!(
        dependencies(text, "pkg").into_iter().collect::<Vec<_>>(),
        ["pkg/Foo"]
    );
}

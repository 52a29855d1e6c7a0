//! `ros2msg` schema texts, the MCAP schema data that rosbag2 writes for each type.
//!
//! A reader (`mcap_ros2`, `rosbags`, Foxglove, `ros2 bag play`) decodes a message from this text
//! alone, so it must carry the type's `.msg` definition and every type it depends on. The layout
//! follows the MCAP registry's `ros2msg` encoding: the top-level text, then for each dependency a
//! line of 80 `=`, a line `MSG: pkg/Type`, and that type's text. The definitions are ROS 2 Jazzy's,
//! with comments dropped and names fully qualified (`std_msgs/Header`, not `Header`), which is
//! what `rosbags` generates and what every parser resolves without package context.

/// One `.msg` definition: its `pkg/Type` name, its text, and the `pkg/Type`s it uses directly.
struct MsgDef {
    name: &'static str,
    text: &'static str,
    deps: &'static [&'static str],
}

const DEFS: &[MsgDef] = &[
    MsgDef {
        name: "builtin_interfaces/Time",
        text: "int32 sec\nuint32 nanosec\n",
        deps: &[],
    },
    MsgDef {
        name: "std_msgs/Header",
        text: "builtin_interfaces/Time stamp\nstring frame_id\n",
        deps: &["builtin_interfaces/Time"],
    },
    MsgDef {
        name: "std_msgs/String",
        text: "string data\n",
        deps: &[],
    },
    MsgDef {
        name: "rosgraph_msgs/Clock",
        text: "builtin_interfaces/Time clock\n",
        deps: &["builtin_interfaces/Time"],
    },
    MsgDef {
        name: "sensor_msgs/PointField",
        // The datatype constants are part of the real .msg; readers expose them.
        text: "uint8 INT8 = 1\nuint8 UINT8 = 2\nuint8 INT16 = 3\nuint8 UINT16 = 4\n\
               uint8 INT32 = 5\nuint8 UINT32 = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n\
               string name\nuint32 offset\nuint8 datatype\nuint32 count\n",
        deps: &[],
    },
    MsgDef {
        name: "sensor_msgs/PointCloud2",
        text: "std_msgs/Header header\nuint32 height\nuint32 width\n\
               sensor_msgs/PointField[] fields\nbool is_bigendian\nuint32 point_step\n\
               uint32 row_step\nuint8[] data\nbool is_dense\n",
        deps: &["std_msgs/Header", "sensor_msgs/PointField"],
    },
    MsgDef {
        name: "sensor_msgs/JointState",
        text: "std_msgs/Header header\nstring[] name\nfloat64[] position\n\
               float64[] velocity\nfloat64[] effort\n",
        deps: &["std_msgs/Header"],
    },
    MsgDef {
        name: "geometry_msgs/Point",
        text: "float64 x\nfloat64 y\nfloat64 z\n",
        deps: &[],
    },
    MsgDef {
        name: "geometry_msgs/Vector3",
        text: "float64 x\nfloat64 y\nfloat64 z\n",
        deps: &[],
    },
    MsgDef {
        name: "geometry_msgs/Quaternion",
        // The real .msg gives w a default of 1; the default does not change the wire format.
        text: "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
        deps: &[],
    },
    MsgDef {
        name: "geometry_msgs/Pose",
        text: "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
        deps: &["geometry_msgs/Point", "geometry_msgs/Quaternion"],
    },
    MsgDef {
        name: "geometry_msgs/PoseStamped",
        text: "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
        deps: &["std_msgs/Header", "geometry_msgs/Pose"],
    },
    MsgDef {
        name: "geometry_msgs/Wrench",
        text: "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n",
        deps: &["geometry_msgs/Vector3"],
    },
    MsgDef {
        name: "geometry_msgs/WrenchStamped",
        text: "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
        deps: &["std_msgs/Header", "geometry_msgs/Wrench"],
    },
    MsgDef {
        name: "sensor_msgs/FluidPressure",
        text: "std_msgs/Header header\nfloat64 fluid_pressure\nfloat64 variance\n",
        deps: &["std_msgs/Header"],
    },
    MsgDef {
        name: "geometry_msgs/Transform",
        text: "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
        deps: &["geometry_msgs/Vector3", "geometry_msgs/Quaternion"],
    },
    MsgDef {
        name: "geometry_msgs/TransformStamped",
        text: "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
        deps: &["std_msgs/Header", "geometry_msgs/Transform"],
    },
    MsgDef {
        name: "tf2_msgs/TFMessage",
        text: "geometry_msgs/TransformStamped[] transforms\n",
        deps: &["geometry_msgs/TransformStamped"],
    },
];

/// The separator line between definitions (mcap.dev/spec/registry, `ros2msg`).
pub const SEPARATOR: &str =
    "================================================================================";

/// `sensor_msgs/msg/PointCloud2` or `sensor_msgs/PointCloud2` → `sensor_msgs/PointCloud2`.
fn short_name(type_name: &str) -> String {
    match type_name.split('/').collect::<Vec<_>>().as_slice() {
        [pkg, "msg", ty] => format!("{pkg}/{ty}"),
        _ => type_name.to_string(),
    }
}

fn find(name: &str) -> Option<&'static MsgDef> {
    DEFS.iter().find(|d| d.name == name)
}

/// The `ros2msg` schema text for a ROS type named like `sensor_msgs/msg/PointCloud2`, or `None`
/// for a type this module does not know.
pub fn msgdef(type_name: &str) -> Option<String> {
    let top = find(&short_name(type_name))?;
    // Dependencies depth first in order of first use, each once: the order rosbag2 and
    // rosbags write, though readers only need each one present.
    let mut order: Vec<&'static MsgDef> = Vec::new();
    fn visit(def: &'static MsgDef, order: &mut Vec<&'static MsgDef>) {
        for dep in def.deps {
            let d = find(dep).expect("every dependency in DEFS is itself in DEFS");
            if !order.iter().any(|o| o.name == d.name) {
                order.push(d);
                visit(d, order);
            }
        }
    }
    visit(top, &mut order);
    let mut out = top.text.to_string();
    for d in order {
        out.push_str(SEPARATOR);
        out.push_str("\nMSG: ");
        out.push_str(d.name);
        out.push('\n');
        out.push_str(d.text);
    }
    Some(out)
}

/// The ROS types [`msgdef`] knows, as `pkg/msg/Type`.
pub fn known_types() -> Vec<String> {
    DEFS.iter()
        .map(|d| d.name.replacen('/', "/msg/", 1))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_texts_carry_their_dependencies() {
        let cases: &[(&str, &[&str])] = &[
            ("rosgraph_msgs/msg/Clock", &["builtin_interfaces/Time"]),
            (
                "sensor_msgs/msg/PointCloud2",
                &[
                    "std_msgs/Header",
                    "builtin_interfaces/Time",
                    "sensor_msgs/PointField",
                ],
            ),
            (
                "sensor_msgs/msg/JointState",
                &["std_msgs/Header", "builtin_interfaces/Time"],
            ),
            (
                "geometry_msgs/msg/PoseStamped",
                &[
                    "std_msgs/Header",
                    "builtin_interfaces/Time",
                    "geometry_msgs/Pose",
                    "geometry_msgs/Point",
                    "geometry_msgs/Quaternion",
                ],
            ),
            (
                "geometry_msgs/msg/WrenchStamped",
                &[
                    "std_msgs/Header",
                    "builtin_interfaces/Time",
                    "geometry_msgs/Wrench",
                    "geometry_msgs/Vector3",
                ],
            ),
            (
                "tf2_msgs/msg/TFMessage",
                &[
                    "geometry_msgs/TransformStamped",
                    "std_msgs/Header",
                    "builtin_interfaces/Time",
                    "geometry_msgs/Transform",
                    "geometry_msgs/Vector3",
                    "geometry_msgs/Quaternion",
                ],
            ),
            ("std_msgs/msg/String", &[]),
        ];
        for (ty, deps) in cases {
            let text = msgdef(ty).unwrap_or_else(|| panic!("{ty} is known"));
            let blocks: Vec<&str> = text.split(&format!("{SEPARATOR}\n")).collect();
            assert_eq!(blocks.len(), deps.len() + 1, "{ty}: {text}");
            for dep in *deps {
                let header = format!("MSG: {dep}\n");
                assert_eq!(
                    blocks.iter().filter(|b| b.starts_with(&header)).count(),
                    1,
                    "{ty} has one block for {dep}"
                );
            }
            // Every line of the separator is exactly 80 '='.
            for line in text.lines().filter(|l| l.starts_with('=')) {
                assert_eq!(line.len(), 80);
                assert!(line.chars().all(|c| c == '='));
            }
        }
    }

    #[test]
    fn pointcloud_fields_and_constants_are_exact() {
        let text = msgdef("sensor_msgs/msg/PointCloud2").unwrap();
        assert!(text.starts_with(
            "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n"
        ));
        assert!(text.contains("uint8 FLOAT32 = 7\n"));
        assert!(text.contains("MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"));
    }

    #[test]
    fn unknown_types_have_no_schema() {
        assert!(msgdef("std_msgs/msg/Nope").is_none());
        assert!(msgdef("sensor_msgs/PointCloud2").is_some());
        assert!(known_types().contains(&"tf2_msgs/msg/TFMessage".to_string()));
    }
}

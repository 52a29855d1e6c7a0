//! The node's parameter services (`ros2 param list/get/set`) and its `~/pause` and `~/reset`
//! services, called over DDS by a ros2-client node in this test, inside a private network
//! namespace (the test re-executes itself under `unshare`: tests/netns.rs).

use fluid_node::ros::msgs::{SetBoolRequest, TriggerRequest, TriggerResponse, WrenchStamped};
use ros2_client::dds::{Client, Context, Node, ServiceMapping};
use ros2_client::qos::{History, WhenFull};
use ros2_client::rcl_interfaces::{
    GetParametersRequest, GetParametersResponse, ListParametersRequest, ListParametersResponse,
    SetParametersRequest, SetParametersResponse,
};
use ros2_client::{
    Message, MessageTypeName, Name, NodeName, NodeOptions, Parameter, ParameterValue, QosProfile,
    ServiceTypeName,
};
use smol::future::FutureExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn qos() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Wait(Duration::from_millis(100)))
        .history(History::KeepLast { depth: 10 })
}

fn call<Req: Message + Clone + 'static, Resp: Message + 'static>(
    node: &Node,
    client: &Client<Req, Resp>,
    req: Req,
) -> Resp {
    smol::block_on(
        async {
            client.wait_for_service(node).await;
            let id = client.async_send_request(req).await.expect("send request");
            Some(client.async_receive_response(id).await.expect("response"))
        }
        .or(async {
            smol::Timer::after(Duration::from_secs(30)).await;
            None
        }),
    )
    .expect("service call timed out after 30 s")
}

#[test]
fn node_services_parameters_over_dds() {
    run_in_namespace("node_services::node_services_parameters_over_dds", false);
}

/// ~/pause and ~/reset over DDS.
#[test]
fn node_services_pause_and_reset() {
    run_in_namespace("node_services::node_services_pause_and_reset", true);
}

fn run_in_namespace(name: &str, pause_reset: bool) {
    let flag = if pause_reset { "1" } else { "" };
    if !crate::netns::enter(name, &[("FLUID_NODE_TEST_PAUSE_RESET", flag)]) {
        return;
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_fluid_node"))
        .args([
            "--ros-args",
            "-p",
            "duration:=0.0",
            "-p",
            "real_time_factor:=0.0",
            "-p",
            "record.enabled:=false",
        ])
        .stdout(Stdio::null())
        .spawn()
        .expect("start fluid_node");
    let result = std::panic::catch_unwind(check_services);
    let _ = child.kill();
    let _ = child.wait();
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
}

fn check_services() {
    let context = Context::new().unwrap();
    let mut node = context
        .new_node(
            NodeName::new("/", "services_test").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let spinner = node.spinner().unwrap();
    std::thread::spawn(move || smol::block_on(spinner.spin()));
    let target = "/fluid_node";
    let list = node
        .create_client::<ListParametersRequest, ListParametersResponse>(
            ServiceMapping::Enhanced,
            &Name::new(target, "list_parameters").unwrap(),
            &ServiceTypeName::new("rcl_interfaces", "ListParameters"),
            qos(),
            qos(),
        )
        .unwrap();
    let get = node
        .create_client::<GetParametersRequest, GetParametersResponse>(
            ServiceMapping::Enhanced,
            &Name::new(target, "get_parameters").unwrap(),
            &ServiceTypeName::new("rcl_interfaces", "GetParameters"),
            qos(),
            qos(),
        )
        .unwrap();
    let set = node
        .create_client::<SetParametersRequest, SetParametersResponse>(
            ServiceMapping::Enhanced,
            &Name::new(target, "set_parameters").unwrap(),
            &ServiceTypeName::new("rcl_interfaces", "SetParameters"),
            qos(),
            qos(),
        )
        .unwrap();
    // Simulated time from a wrench's stamp: ros2-client's own node already holds a /clock
    // reader typed builtin_interfaces/Time (ros2-client's src/node.rs), so a second reader of the
    // standard rosgraph_msgs/Clock cannot be made in this process.
    let clock_topic = node
        .create_topic(
            &Name::new("/fluid_node/upper_arm", "wrench").unwrap(),
            MessageTypeName::new("geometry_msgs", "WrenchStamped"),
            &qos(),
        )
        .unwrap();
    let clock = node
        .create_subscription::<WrenchStamped>(&clock_topic, Some(qos()))
        .unwrap();
    // The newest wrench stamp seen by the end of `wait`. A paused node publishes nothing, so
    // the stamp carries over from one call to the next: "no new message" reads as "the clock
    // stayed where it was".
    let last = std::cell::Cell::new(None::<f64>);
    let latest_clock = |wait: Duration| -> f64 {
        let end = Instant::now() + wait;
        while Instant::now() < end || last.get().is_none() {
            while let Ok(Some((c, _))) = clock.take() {
                last.set(Some(c.header.stamp.as_secs()));
            }
            std::thread::sleep(Duration::from_millis(20));
            assert!(
                Instant::now() < end + Duration::from_secs(30),
                "no wrench stamps"
            );
        }
        last.get().unwrap()
    };

    // The parameter table over `ros2 param list/get`.
    let names = call(
        &node,
        &list,
        ListParametersRequest {
            prefixes: vec![],
            depth: 0,
        },
    )
    .result
    .names;
    for p in fluid_node::ros::param_table::PARAMS {
        assert!(
            names.iter().any(|n| n == p.name),
            "{} not listed in {names:?}",
            p.name
        );
    }
    let values = call(
        &node,
        &get,
        GetParametersRequest {
            names: vec!["world_frame".into(), "cloud_rate".into()],
        },
    )
    .values;
    let values: Vec<ParameterValue> = values.into_iter().map(ParameterValue::from).collect();
    assert_eq!(values[0], ParameterValue::String("world".into()));
    assert_eq!(values[1], ParameterValue::Double(30.0));
    if std::env::var("FLUID_NODE_TEST_PAUSE_RESET").unwrap_or_default() != "1" {
        return check_parameters(&node, &get, &set);
    }
    // ~/pause stops simulated time; resuming restarts it; ~/reset takes it back to 0.
    let pause = node
        .create_client::<SetBoolRequest, TriggerResponse>(
            ServiceMapping::Enhanced,
            &Name::new(target, "pause").unwrap(),
            &ServiceTypeName::new("std_srvs", "SetBool"),
            qos(),
            qos(),
        )
        .unwrap();
    let reset = node
        .create_client::<TriggerRequest, TriggerResponse>(
            ServiceMapping::Enhanced,
            &Name::new(target, "reset").unwrap(),
            &ServiceTypeName::new("std_srvs", "Trigger"),
            qos(),
            qos(),
        )
        .unwrap();
    let t0 = latest_clock(Duration::from_millis(500));
    let r = call(&node, &pause, SetBoolRequest { data: true });
    assert!(r.success);
    let a = latest_clock(Duration::from_millis(300));
    let b = latest_clock(Duration::from_millis(700));
    assert!(
        a >= t0 && (b - a).abs() < 1e-9,
        "paused, yet the clock went {a} → {b}"
    );
    assert!(call(&node, &pause, SetBoolRequest { data: false }).success);
    let c = latest_clock(Duration::from_millis(700));
    assert!(c > b, "resumed, yet the clock stayed at {c}");
    let r = call(
        &node,
        &reset,
        TriggerRequest {
            structure_needs_at_least_one_member: 0,
        },
    );
    assert!(r.success, "{r:?}");
    let d = latest_clock(Duration::from_millis(300));
    assert!(d < c, "after ~/reset the clock is at {d}, was {c}");
}

fn check_parameters(
    node: &Node,
    get: &Client<GetParametersRequest, GetParametersResponse>,
    set: &Client<SetParametersRequest, SetParametersResponse>,
) {
    // A runtime parameter is set; a read-only one is refused with the reason.
    let results = call(
        node,
        set,
        SetParametersRequest {
            parameter: vec![
                Parameter {
                    name: "cloud_rate".into(),
                    value: ParameterValue::Double(10.0),
                }
                .into(),
                Parameter {
                    name: "world_frame".into(),
                    value: ParameterValue::String("map".into()),
                }
                .into(),
            ],
        },
    )
    .results;
    assert!(results[0].successful, "{:?}", results[0]);
    assert!(
        !results[1].successful && results[1].reason.contains("read-only"),
        "{:?}",
        results[1]
    );
    let v = call(
        node,
        get,
        GetParametersRequest {
            names: vec!["cloud_rate".into()],
        },
    )
    .values;
    let v: Vec<ParameterValue> = v.into_iter().map(ParameterValue::from).collect();
    assert_eq!(v[0], ParameterValue::Double(10.0), "cloud_rate was set");
}

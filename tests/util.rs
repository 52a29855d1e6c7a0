//! Small fixtures shared by the test modules.

use fluid_node::cases::{self, RunOptions};
use serde_json::{Map, Value};

/// Runs a `fluid_bench` case in-process on a pool of `threads` threads and returns its JSON.
pub fn run_case(
    name: &str,
    opts: RunOptions,
    threads: usize,
) -> anyhow::Result<Map<String, Value>> {
    let case = cases::find(name).expect("case exists");
    pool(threads).install(|| cases::run(case, &opts, &mut |_, _| {}))
}

pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

pub fn field(out: &Map<String, Value>, key: &str) -> f64 {
    out.get(key)
        .and_then(Value::as_f64)
        .unwrap_or_else(|| panic!("field {key} missing in {out:?}"))
}

pub fn set(key: &str, value: &str) -> (String, String) {
    (key.to_string(), value.to_string())
}

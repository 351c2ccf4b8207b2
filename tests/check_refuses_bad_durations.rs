//! Durations written in a tree are checked by `mantis check` (issue 19): a
//! `WaitForInstruction` timeout of 1e30 s or `inf` passed `check` and then panicked
//! `Duration::from_secs_f64` when the node ran; `--wait-for-monitor` beyond the range is
//! refused before anything runs.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support/collected.rs"]
mod collected;

use std::time::Duration;

use collected::{Mantis, temp_dir};

/// Regression: `<WaitForInstruction timeout_s="1e30"/>` (or `inf`) passed `mantis check`.
#[test]
fn timeouts_out_of_range_fail_check_at_their_attribute() {
    let dir = temp_dir("durations");
    for bad in ["1e30", "inf", "-1", "NaN"] {
        let path = dir.join("wait.xml");
        std::fs::write(
            &path,
            format!(
                "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Ask\">\n  \
                 <WaitForInstruction topic=\"door\" timeout_s=\"{bad}\"/>\n\
                 </BehaviorTree>\n</root>\n"
            ),
        )
        .unwrap();
        let mut check = Mantis::start(&["check", &path.display().to_string()]);
        let status = check.wait(Duration::from_secs(30));
        let output = check.stdout() + &check.stderr();
        assert_eq!(status.code(), Some(1), "{bad}: {output}");
        assert!(
            output.contains("wait.xml:3:47: port `timeout_s` of `WaitForInstruction`")
                && output.contains("valid: 0 to 1e9 seconds"),
            "{bad}: {output}"
        );
    }
}

#[test]
fn a_wait_for_monitor_beyond_the_range_is_refused() {
    let mut exec = Mantis::start(&[
        "exec",
        "tests/trees/count_to_three.xml",
        "--clock",
        "wall",
        "--wait-for-monitor",
        "1e300",
    ]);
    let status = exec.wait(Duration::from_secs(30));
    let stderr = exec.stderr();
    assert_eq!(status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--wait-for-monitor = 1e300 s is out of range"),
        "{stderr}"
    );
}

//! The Octave/MATLAB snippet of docs/export.md, run as written with GNU Octave and its control
//! package on `secaflex export --format m`: the poles and zeros (`pole`, `zero`: SLICOT) of five
//! channels agree with `secaflex datasheet --json` (an independent computation on M and K) at
//! θ2 = 0° and 90°.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::support::clients;

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

use clients::{
    check_all, check_spec, doc_block, missing, run_doc_command, run_doc_command_with, work_dir,
    ClientRoots, Root, ANY_ARMS, THETAS,
};

const INSTALL: &str =
    "apt-get install octave octave-control (Debian/Ubuntu; octave-cli and its control package)";

fn has_octave() -> bool {
    Command::new("octave-cli")
        .args([
            "--no-gui",
            "--quiet",
            "--norc",
            "--eval",
            "pkg load control",
        ])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// What the test appends to the snippet: one line per root, `P|Z output/input re im`, for
/// each `(output, input)` channel.
fn harness(channels: &[(&str, &str)]) -> String {
    let cells: Vec<String> = channels
        .iter()
        .map(|(y, u)| format!("'{y}', '{u}'"))
        .collect();
    format!(
        "
% Appended by the test: the poles and zeros of each channel, one per line.
channels = {{{}}};
for i = 1:size(channels, 1)
  h = sys(channels{{i, 1}}, channels{{i, 2}});
  p = pole(h);
  z = zero(h);
  for k = 1:numel(p)
    printf('P %s/%s %.17g %.17g\\n', channels{{i, 1}}, channels{{i, 2}}, real(p(k)), imag(p(k)));
  end
  for k = 1:numel(z)
    printf('Z %s/%s %.17g %.17g\\n', channels{{i, 1}}, channels{{i, 2}}, real(z(k)), imag(z(k)));
  end
end
",
        cells.join("; ")
    )
}

/// (poles, zeros) of each "output/input".
type Found = HashMap<String, (Vec<Root>, Vec<Root>)>;

/// Runs the doc's snippet with the harness for `channels` in `dir` (where the export is).
fn run_client(dir: &Path, channels: &[(&str, &str)]) -> Found {
    let snippet = doc_block("matlab");
    let script = dir.join("check_export.m");
    std::fs::write(&script, format!("{snippet}{}", harness(channels))).unwrap();
    let out = Command::new("octave-cli")
        .args(["--no-gui", "--quiet", "--norc", "check_export.m"])
        .current_dir(dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{}: {}\n{stdout}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let mut found = Found::new();
    for line in stdout.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if let [kind @ ("P" | "Z"), channel, re, im] = f[..] {
            let z = [re.parse().unwrap(), im.parse().unwrap()];
            let e = found.entry(channel.to_string()).or_default();
            if kind == "P" {
                e.0.push(z)
            } else {
                e.1.push(z)
            }
        }
    }
    found
}

fn client_roots(found: &mut Found, y: &str, u: &str) -> ClientRoots {
    let (poles, zeros) = found.remove(&format!("{y}/{u}")).unwrap_or_default();
    ClientRoots { poles, zeros }
}

#[test]
fn octave_reproduces_the_data_sheet() {
    if !has_octave() {
        missing("octave-cli with the control package", INSTALL);
        return;
    }
    let channels: Vec<(&str, &str)> = clients::CHANNELS.iter().map(|(_, y, u)| (*y, *u)).collect();
    for theta in THETAS {
        let dir = work_dir(&format!("octave-{theta}"));
        // The command line the doc shows, then its snippet, as written.
        run_doc_command("matlab", &dir, theta);
        let mut found = run_client(&dir, &channels);
        check_all("Octave", theta, |y, u| client_roots(&mut found, y, u));
    }
}

/// The same snippet on the one-link and the three-link arms (`--spec`): poles and zeros of
/// colocated and non-colocated channels against `datasheet --spec … --json`.
#[test]
fn octave_reproduces_the_data_sheet_of_any_arm() {
    if !has_octave() {
        missing("octave-cli with the control package", INSTALL);
        return;
    }
    for (spec, channels) in ANY_ARMS {
        let name = spec.trim_start_matches("specs/").trim_end_matches(".toml");
        let dir = work_dir(&format!("octave-{name}"));
        run_doc_command_with("matlab", &dir, &["--spec", spec]);
        let mut found = run_client(&dir, channels);
        check_spec("Octave", spec, channels, |y, u| {
            client_roots(&mut found, y, u)
        });
    }
}

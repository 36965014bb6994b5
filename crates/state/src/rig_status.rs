//! What the page says about a connected rig: the numbers behind the Rig panel's status line,
//! and the line itself.

/// What the page says about a connected rig (the shell adds the port and baud rate).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RigStatus {
    /// The dialect in use (`auto` while still detecting).
    pub dialect: &'static str,
    /// Readings decoded.
    pub readings: u64,
    /// Readings per second over the last few seconds.
    pub readings_per_s: f64,
    /// Sweeps seen.
    pub sweeps: usize,
    /// Bad records.
    pub bad: u64,
    /// Readings without an echo (ticks at the rim, never particles).
    pub no_echo: u64,
    /// Partial first records dropped (one per connection; not counted as bad).
    pub partial: u64,
    /// Bytes received.
    pub bytes: usize,
    /// The firmware's hello line.
    pub hello: Option<String>,
}

fn plural(n: impl Into<u64>, one: &str, many: &str) -> String {
    let n = n.into();
    format!("{n} {}", if n == 1 { one } else { many })
}

impl RigStatus {
    /// The status line, e.g. "Arduino (2341:0043) · 115200 baud · connected · 9.8 readings/s ·
    /// 40 readings (2 no echo) · 3 sweeps · format sonarmap". `state` is "connected",
    /// "disconnected", … as the shell knows it.
    pub fn summary(&self, port: &str, baud: u32, state: &str) -> String {
        let mut s = format!(
            "{port} · {baud} baud · {state} · {} readings/s · {} ({} no echo) · {}",
            sonarmap_core::numfmt::floatfmt::fixed(self.readings_per_s, 1),
            plural(self.readings, "reading", "readings"),
            self.no_echo,
            plural(self.sweeps as u64, "sweep", "sweeps"),
        );
        if self.partial > 0 {
            s.push_str(&format!(
                " · {} dropped",
                plural(self.partial, "partial start record", "partial start records")
            ));
        }
        s.push_str(&format!(" · format {}", self.dialect));
        s
    }

    /// The simulated rig's line: it has no port, only its numbers.
    pub fn simulated(&self) -> String {
        format!(
            "No rig connected: the simulated rig is playing ({} readings, {} sweeps). Connect a real one any time.",
            self.readings, self.sweeps
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_line_counts_in_words() {
        let mut s = RigStatus {
            dialect: "sonarmap",
            readings: 1,
            readings_per_s: 9.84,
            sweeps: 3,
            bad: 0,
            no_echo: 2,
            partial: 0,
            bytes: 10,
            hello: None,
        };
        assert_eq!(
            s.summary("Arduino", 115_200, "connected"),
            "Arduino · 115200 baud · connected · 9.8 readings/s · 1 reading (2 no echo) · 3 sweeps · format sonarmap"
        );
        s.partial = 2;
        s.sweeps = 1;
        assert!(s.summary("p", 9600, "unplugged").contains("1 sweep · 2 partial start records dropped · format"));
        assert!(s.simulated().contains("(1 readings, 1 sweeps)"));
    }
}

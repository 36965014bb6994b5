//! `sonarmap calibrate`: fit the rig's range calibration from objects at known distances and
//! print it as options ready to paste (the fit itself is the core's `calibrate`).

use std::io::Write;

use super::args::CalibrateArgs;
use sonarmap_core::calibrate::calibrate;
use sonarmap_core::numfmt::fmt_num;

/// `sonarmap calibrate --help`.
pub const HELP: &str = "\
sonarmap calibrate — fit a rig's range calibration from objects at known distances

USAGE:
    sonarmap calibrate FILE --target RANGE[@BEARING] [--target …] [ANALYZE OPTIONS] [--json]

Hobby rigs read short: the common sketches compute `duration * 0.034 / 2` (0.9 % short of
343 m/s) in whole centimetres, so every range is 1–2 % low. Put objects at distances you
measured with a tape (from the sensor to the object's nearest surface), record a few sweeps,
and give each object as a target. Each sweep's shown cluster nearest each target is found (with
a bearing: within 10° of it, the one nearest the target's place; without: the one nearest its
range), measured as the mean of its middle half of ranges, and least squares over every pair
fits

    one target:   S = Σ m·t / Σ m²,  O = 0
    two or more:  S = Σ (m − m̄)(t − t̄) / Σ (m − m̄)²,  O = t̄ − S·m̄

so that range' = S·range + O. The first line printed is the options to paste into `analyze`
(or the page's Format panel); the fit is composed with any --range-scale/--range-offset given,
so it can be refined. The lines after it (`#`) tell each target's pairs and the residual.

    sonarmap calibrate desk.txt --target 50@90 --target 150@60

OPTIONS:
        --target RANGE[@BEARING]
                            An object RANGE cm away (its nearest surface), at BEARING degrees
                            (0 = right, 90 = ahead) if given. At least one; two or more at
                            different distances fit an offset too.
        --json              Print JSON (range_scale, range_offset_cm, the pairs, the residual).
    Every option of `analyze` (threshold, minimum weight, method, decoder settings, …) is taken
    too: the clusters are found as `analyze` finds them.

EXIT STATUS:
    0  fitted    1  unreadable input, or no fit (a target not found, targets at one range)
    2  bad usage
";

/// Runs `calibrate`: the fit on standard output, or the reason on standard error.
pub fn run(a: &CalibrateArgs, out: &mut dyn Write, err: &mut dyn Write) -> u8 {
    let super::Prepared { analysis, .. } = match super::prepare(&a.analyze, err) {
        Ok(parts) => parts,
        Err(code) => return code,
    };
    let c = match calibrate(&analysis, &a.targets, a.analyze.decoder.range) {
        Ok(c) => c,
        Err(e) => {
            let _ = writeln!(err, "sonarmap: {e}");
            return 1;
        }
    };
    let (scale, offset) = (fmt_num(c.range.scale, 6), fmt_num(c.range.offset_cm, 3));
    let text = if a.analyze.json {
        let pairs: Vec<serde_json::Value> = c
            .pairs
            .iter()
            .map(|p| serde_json::json!({ "target": p.target + 1, "measured_cm": p.measured_cm, "true_cm": p.true_cm }))
            .collect();
        let doc = serde_json::json!({
            "range_scale": c.range.scale,
            "range_offset_cm": c.range.offset_cm,
            "options": format!("--range-scale {scale} --range-offset {offset}"),
            "rms_cm": c.rms_cm,
            "pairs": pairs,
        });
        match super::pretty_json(&doc, err) {
            Ok(s) => s,
            Err(code) => return code,
        }
    } else {
        let mut s = format!("--range-scale {scale} --range-offset {offset}\n");
        for (k, t) in a.targets.iter().enumerate() {
            let mine: Vec<f64> = c.pairs.iter().filter(|p| p.target == k).map(|p| p.measured_cm).collect();
            let mean = mine.iter().sum::<f64>() / mine.len().max(1) as f64;
            let at = t.bearing_deg.map(|b| format!(" at {}°", fmt_num(b, 3))).unwrap_or_default();
            s.push_str(&format!(
                "# target {}: {} cm{at}, found in {} sweeps, measured {} cm on average\n",
                k + 1,
                fmt_num(t.range_cm, 3),
                mine.len(),
                fmt_num(mean, 3)
            ));
        }
        s.push_str(&format!("# residual {} cm (root mean square, after the fit)\n", fmt_num(c.rms_cm, 3)));
        s
    };
    super::write_all(out, &text)
}

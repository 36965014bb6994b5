//! Decoder tests: stream tables per dialect, auto-detection, and chunking properties.

use super::*;

fn decode_with(config: DecoderConfig, chunks: &[&[u8]]) -> (Vec<Record>, Decoder) {
    let mut d = Decoder::new(config);
    let mut out = Vec::new();
    for c in chunks {
        d.push(c, &mut out);
    }
    d.finish(&mut out);
    (out, d)
}

fn decode_all(chunks: &[&[u8]]) -> (Vec<Record>, Decoder) {
    decode_with(DecoderConfig::default(), chunks)
}

fn reading(angle_deg: f64, range_cm: Option<f64>, line: u64) -> Record {
    Record::Reading(Reading::new(angle_deg, range_cm, line))
}

/// (angle, range) of every reading.
fn pairs(records: &[Record]) -> Vec<(f64, Option<f64>)> {
    records
        .iter()
        .filter_map(|r| match r {
            Record::Reading(r) => Some((r.angle_deg, r.range_cm().map(|v| (v * 1000.0).round() / 1000.0))),
            _ => None,
        })
        .collect()
}

fn bad_lines(records: &[Record]) -> Vec<(u64, String)> {
    records
        .iter()
        .filter_map(|r| match r {
            Record::Bad(b) => Some((b.line, b.escaped())),
            _ => None,
        })
        .collect()
}

#[test]
fn polar_with_header_comments_crlf_and_no_echo() {
    let (out, d) = decode_all(&[b"\xEF\xBB\xBFangle,distance\r\n# rig v1\r\n0,12.5\r\n1,0\r\n\r\n2,13"]);
    assert_eq!(pairs(&out), vec![(0.0, Some(12.5)), (1.0, None), (2.0, Some(13.0))]);
    assert!(out.contains(&reading(2.0, Some(13.0), 6)));
    assert_eq!(d.format(), Some(Format::Polar));
    assert_eq!(d.dialect(), Dialect::Lines);
    let s = d.stats();
    assert_eq!((s.lines, s.headers, s.comments, s.blank, s.readings, s.no_echo, s.bad), (6, 1, 1, 1, 3, 1, 0));
}

#[test]
fn headerless_is_polar() {
    let (out, d) = decode_all(&[b"10,20\n"]);
    assert_eq!(out, vec![reading(10.0, Some(20.0), 1)]);
    assert_eq!(d.format(), Some(Format::Polar));
}

#[test]
fn cartesian_needs_its_header() {
    let (out, d) = decode_all(&[b"x,y\n1.5,-2\n"]);
    assert_eq!(out, vec![Record::Point { pos: Point::new(1.5, -2.0), line: 2 }]);
    assert_eq!(d.format(), Some(Format::Cartesian));
    assert_eq!(d.stats().points, 1);
}

#[test]
fn bad_lines_are_reported_and_the_rest_kept() {
    let (out, d) = decode_all(&[b"angle,distance\n0,10\ngarbage 1\n\xff\xfe,1\n2,-4\nx,y\n3,11\n"]);
    assert_eq!(
        bad_lines(&out),
        vec![(3, "garbage 1".into()), (4, "\\xff\\xfe,1".into()), (5, "2,-4".into()), (6, "x,y".into())]
    );
    assert_eq!(d.stats().readings, 2);
    assert_eq!(d.stats().bad, 4);
}

#[test]
fn overlong_line_is_one_bad_record() {
    let mut big = vec![b'7'; DEFAULT_MAX_LINE + 100];
    big.extend_from_slice(b"\n5,6\n");
    let (out, _) = decode_with(DecoderConfig { dialect: Dialect::Lines, ..Default::default() }, &[&big]);
    assert!(
        matches!(&out[0], Record::Bad(b) if b.reason == BadReason::TooLong { dropped: 100 } && b.raw.len() == DEFAULT_MAX_LINE)
    );
    assert_eq!(out[1], reading(5.0, Some(6.0), 2));
}

#[test]
fn escape_round_trips() {
    let all: Vec<u8> = (0..=255u8).collect();
    assert_eq!(unescape_bytes(&escape_bytes(&all)), Some(all));
    assert_eq!(escape_bytes(b"a\\b\t\r\n\x00"), "a\\\\b\\t\\r\\n\\x00");
    assert_eq!(unescape_bytes("\\q"), None);
    assert_eq!(unescape_bytes("\\x4"), None);
}

/// A dialect case: the stream, its dialect, its readings.
type Case = (&'static [u8], Dialect, Vec<(f64, Option<f64>)>);

/// One stream per dialect, auto-detected.
fn dialect_table() -> Vec<Case> {
    vec![
        (
            b"#sonarmap-rig,1.0,step=1,settle_ms=40,max_cm=400,baud=115200\n0,50.5\n1,-\n2,51\n#sweep,1\n2,51.5\n#ack,pause\n",
            Dialect::Sonarmap,
            vec![(0.0, Some(50.5)), (1.0, None), (2.0, Some(51.0)), (2.0, Some(51.5))],
        ),
        (b"Radar Start\n15,30.16,31.17,0.18,650.", Dialect::Period, vec![(15.0, Some(30.0)), (16.0, Some(31.0)), (17.0, None), (18.0, None)]),
        (b"15,30\r\n16,31.5\r\n17,32,wall\r\n18,0\r\n", Dialect::Lines, vec![(15.0, Some(30.0)), (16.0, Some(31.5)), (17.0, Some(32.0)), (18.0, None)]),
        (b"15*30#16*31#17*32#18*33#", Dialect::Star, vec![(15.0, Some(30.0)), (16.0, Some(31.0)), (17.0, Some(32.0)), (18.0, Some(33.0))]),
        (b"15,30;16,31.5;17,32;18,33;", Dialect::Semicolon, vec![(15.0, Some(30.0)), (16.0, Some(31.5)), (17.0, Some(32.0)), (18.0, Some(33.0))]),
        (b"15:30\n16:31\n17:32\n18:33\n", Dialect::Colon, vec![(15.0, Some(30.0)), (16.0, Some(31.0)), (17.0, Some(32.0)), (18.0, Some(33.0))]),
        (b"(15, 30)\n(16, 31)\n(17, 32)\n(18, 33)\n", Dialect::Paren, vec![(15.0, Some(30.0)), (16.0, Some(31.0)), (17.0, Some(32.0)), (18.0, Some(33.0))]),
        (
            "Angle: 15 Distance: 30 cm\nAngle: 16°, Distance: 31cm\nAngle: 17 Distance: 320 mm\nAngle: 18 Distance: 0 cm\n".as_bytes(),
            Dialect::Labelled,
            vec![(15.0, Some(30.0)), (16.0, Some(31.0)), (17.0, Some(32.0)), (18.0, None)],
        ),
        (
            b"Type,D0,D1,D2,D3,D4,D5,D6,D7,D8,D9\n1,10,11,12,13,0,15,16,17,18,19\n",
            Dialect::PerSweep,
            (0..10).map(|k| (k as f64, if k == 4 { None } else { Some(10.0 + k as f64) })).collect(),
        ),
    ]
}

#[test]
fn every_dialect_is_detected_and_decoded() {
    for (bytes, dialect, want) in dialect_table() {
        let (out, d) = decode_all(&[bytes]);
        assert_eq!(d.dialect(), dialect, "{}", String::from_utf8_lossy(bytes));
        assert_eq!(pairs(&out), want, "{dialect}");
        assert_eq!(d.stats().bad, 0, "{dialect}: {:?}", bad_lines(&out));
        // The same stream with the dialect given explicitly reads the same.
        let (forced, _) = decode_with(DecoderConfig { dialect, ..Default::default() }, &[bytes]);
        assert_eq!(pairs(&forced), want, "{dialect} forced");
    }
}

#[test]
fn firmware_markers_and_metadata_are_records() {
    let (out, d) = decode_all(&[b"#sonarmap-rig,1.0,step=1\n0,50\n#sweep,1\n#ack,step,2\n#err,step must be 1-30\n"]);
    assert_eq!(d.hello(), Some("#sonarmap-rig,1.0,step=1"));
    assert!(out.contains(&Record::SweepEnd { line: 3, number: Some(1) }));
    let kinds: Vec<MetaKind> =
        out.iter().filter_map(|r| if let Record::Meta(m) = r { Some(m.kind) } else { None }).collect();
    assert_eq!(kinds, vec![MetaKind::Hello, MetaKind::Ack, MetaKind::DeviceError]);
}

#[test]
fn units_sentinels_range_limit_and_angle_conventions() {
    let cfg = |units, sentinel, offset, direction| DecoderConfig {
        dialect: Dialect::Lines,
        units,
        no_echo: NoEcho { sentinel, max_range_cm: 400.0 },
        angle: AngleConvention { offset_deg: offset, direction },
        ..Default::default()
    };
    let (out, _) = decode_with(cfg(Units::Mm, None, 0.0, 1.0), &[b"0,125\n1,0.00\n2,4500\n"]);
    assert_eq!(pairs(&out), vec![(0.0, Some(12.5)), (1.0, None), (2.0, None)]);
    let (out, _) = decode_with(cfg(Units::Us, None, 0.0, 1.0), &[b"0,5831\n1,38000\n"]);
    assert_eq!(pairs(&out), vec![(0.0, Some(100.002)), (1.0, None)]);
    let (out, _) = decode_with(cfg(Units::Cm, Some(308.7), 0.0, 1.0), &[b"0,308.7\n1,308.6\n2,646.9\n"]);
    assert_eq!(pairs(&out), vec![(0.0, None), (1.0, Some(308.6)), (2.0, None)]);
    // Signed angles, 0 ahead, positive to the right.
    let (out, _) = decode_with(cfg(Units::Cm, None, 90.0, -1.0), &[b"-90,10\n0,10\n90,10\n"]);
    assert_eq!(pairs(&out), vec![(180.0, Some(10.0)), (90.0, Some(10.0)), (0.0, Some(10.0))]);
    let (out, _) = decode_with(cfg(Units::Inch, None, 0.0, 1.0), &[b"0,10\n"]);
    assert_eq!(pairs(&out), vec![(0.0, Some(25.4))]);
}

#[test]
fn per_sweep_layout_and_tags() {
    let cfg = DecoderConfig {
        dialect: Dialect::PerSweep,
        sweep_layout: SweepLayout { start_deg: 120.0, step_deg: -1.0 },
        ..Default::default()
    };
    let (out, d) = decode_with(cfg, &[b"Type,Distance0,Distance1,Distance2\n1,86,0,85\n0,70,71,72\n"]);
    assert_eq!(pairs(&out)[..3], [(120.0, Some(86.0)), (119.0, None), (118.0, Some(85.0))]);
    assert_eq!(d.stats().sweep_marks, 2);
    let tags: Vec<(&str, usize)> = out
        .iter()
        .filter_map(|r| if let Record::Tag { label, readings } = r { Some((label.as_str(), *readings)) } else { None })
        .collect();
    assert_eq!(tags, [("1", 3), ("0", 3)]);
}

#[test]
fn live_streams_drop_the_partial_first_record() {
    let live = DecoderConfig { live: true, ..Default::default() };
    let (out, d) = decode_with(live, &[b"3.4\n90,50\n91,51\n92,52\n93,53\n"]);
    assert_eq!(pairs(&out).len(), 4);
    assert_eq!(d.stats().partial_start, 1);
    assert_eq!(d.stats().bad, 0);
    // The unterminated last record of a live stream is cut off, not a reading.
    let (out, d) = decode_with(live, &[b"3.4\n90,50\n91,51\n92,52\n93,53\n94,5"]);
    assert_eq!(pairs(&out).len(), 4);
    assert_eq!(d.stats().partial_end, 1);
    // A hello at the very start is whole: nothing is dropped.
    let (out, d) = decode_with(live, &[b"#sonarmap-rig,1.0\n90,50\n"]);
    assert_eq!(pairs(&out).len(), 1);
    assert_eq!(d.stats().partial_start, 0);
}

#[test]
fn detection_waits_for_enough_records_then_streams() {
    let mut d = Decoder::default();
    let mut out = Vec::new();
    d.push(b"15,30.16,31.", &mut out);
    assert!(out.is_empty(), "two records are not enough to choose");
    assert_eq!(d.dialect(), Dialect::Auto);
    d.push(b"17,32.18,33.19,34.", &mut out);
    assert_eq!(d.dialect(), Dialect::Period);
    assert_eq!(pairs(&out).len(), 5);
    d.push(b"20,35.", &mut out);
    assert_eq!(pairs(&out).len(), 6);
}

#[test]
fn noise_without_records_falls_back_to_lines_and_is_all_reported() {
    let noise: Vec<u8> = (0..(DETECT_LIMIT + 10)).map(|i| (i * 7 % 251) as u8).collect();
    let (out, d) = decode_all(&[&noise]);
    assert_eq!(d.dialect(), Dialect::Lines);
    assert_eq!(d.stats().readings, 0);
    assert!(d.stats().bad > 0);
    assert!(bad_lines(&out).len() as u64 == d.stats().bad);
}

/// Found by fuzzing (`recording` target): with two hellos (the board reset mid-stream) the
/// decoder reported the latest, so a log read in slices (the page's worker) kept another hello
/// than the same log read whole (the CLI). The first one is kept.
#[test]
fn the_first_hello_is_kept() {
    let text: &[u8] = b"#sonarmap-rig,1.0,step=1\n90,50\n#sonarmap-rig,1.0,step=5\n91,51\n";
    let (_, whole) = decode_all(&[text]);
    let (_, bytewise) = decode_all(&text.chunks(1).collect::<Vec<_>>());
    assert_eq!(whole.hello(), Some("#sonarmap-rig,1.0,step=1"));
    assert_eq!(bytewise.hello(), whole.hello());
    assert_eq!(whole.stats().comments, 2, "both are still reported");
}

#[cfg(not(target_arch = "wasm32"))]
mod properties {
    use super::*;
    use proptest::prelude::*;

    fn sample_log() -> impl Strategy<Value = Vec<u8>> {
        let line = prop_oneof![
            (0u32..=180, 0u32..4000).prop_map(|(a, d)| format!("{a},{}.{}", d / 10, d % 10)),
            Just("# comment".to_string()),
            Just(String::new()),
            Just("angle,distance".to_string()),
            "[ -~]{0,12}",
        ];
        (proptest::collection::vec(line, 0..40), any::<bool>())
            .prop_map(|(lines, crlf)| lines.join(if crlf { "\r\n" } else { "\n" }).into_bytes())
    }

    fn split<'a>(bytes: &'a [u8], cuts: &[prop::sample::Index]) -> Vec<&'a [u8]> {
        let mut points: Vec<usize> = cuts.iter().map(|i| i.index(bytes.len() + 1)).collect();
        points.sort_unstable();
        let mut chunks = Vec::new();
        let mut start = 0;
        for p in points {
            chunks.push(&bytes[start..p]);
            start = p;
        }
        chunks.push(&bytes[start..]);
        chunks
    }

    proptest! {
        #[test]
        fn the_quick_number_reader_gives_the_librarys_value(s in "-?[0-9]{0,17}(\\.[0-9]{0,17})?") {
            let quick = crate::numfmt::plain_decimal(&s);
            let library = s.parse::<f64>().ok();
            if let Some(v) = quick {
                prop_assert_eq!(Some(v.to_bits()), library.map(f64::to_bits));
            }
        }

        #[test]
        fn the_quick_pair_reader_reads_what_the_full_reader_reads(
            s in "[ \t]{0,2}-?[0-9]{0,4}(\\.[0-9]{0,3})?[ \t]{0,2}[,;]?[ \t\u{a0}]{0,2}(-|-?[0-9]{0,4}(\\.[0-9]{0,3})?|x|1e3)[ \t\r#,]{0,2}",
            d in 0usize..3,
        ) {
            use crate::decode::config::Dialect;
            let dialect = [Dialect::Auto, Dialect::Sonarmap, Dialect::Lines][d];
            if let Some(quick) = crate::decode::text::quick_pair(dialect, s.as_bytes()) {
                prop_assert_eq!(format!("{quick:?}"), format!("{:?}", crate::decode::text::parse_unit(dialect, &s)));
            }
        }

        #[test]
        fn the_quick_trim_is_trim(s in "[ \t\r\n\u{b}\u{c}\u{a0}\u{2003}\u{85}a-c,é]{0,12}") {
            prop_assert_eq!(crate::decode::text::trim(&s), s.trim());
        }
    }

    proptest! {
        /// Wherever the chunk boundaries fall, the records are the same (text logs).
        #[test]
        fn chunk_split_invariance(bytes in sample_log(), cuts in proptest::collection::vec(any::<prop::sample::Index>(), 0..8)) {
            let (whole, _) = decode_all(&[&bytes]);
            let (split, _) = decode_all(&split(&bytes, &cuts));
            prop_assert_eq!(whole, split);
        }

        /// Every dialect's stream, cut into random chunks and joined at an arbitrary byte (as a
        /// page does when it connects mid-record), decodes the same however it is chunked, and
        /// after the cut gives the tail of the full stream's readings.
        #[test]
        fn every_dialect_joined_mid_stream(which in 0usize..9, start in any::<prop::sample::Index>(), cuts in proptest::collection::vec(any::<prop::sample::Index>(), 0..8), live in any::<bool>()) {
            let (bytes, dialect, _) = dialect_table().swap_remove(which);
            // Repeat the records so detection has enough to go on after any cut.
            let stream: Vec<u8> = bytes.repeat(4);
            let tail = &stream[start.index(stream.len())..];
            let cfg = DecoderConfig { live, dialect: Dialect::Auto, ..Default::default() };
            let (whole, d) = decode_with(cfg, &[tail]);
            let (chunked, _) = decode_with(cfg, &split(tail, &cuts));
            prop_assert_eq!(&whole, &chunked);
            if tail.len() > bytes.len() * 2 {
                let detected = d.dialect();
                let same_family = detected == dialect
                    || (matches!(dialect, Dialect::Sonarmap | Dialect::Lines) && matches!(detected, Dialect::Sonarmap | Dialect::Lines));
                prop_assert!(same_family, "{} detected as {}", dialect, detected);
                let (full, _) = decode_with(DecoderConfig { dialect, ..Default::default() }, &[&stream]);
                let full = pairs(&full);
                // Every reading after the first (possibly partial) record is one of the stream's.
                let first_line = whole.iter().find_map(|r| if let Record::Reading(r) = r { Some(r.line) } else { None });
                let after: Vec<Record> = whole.iter().filter(|r| !matches!(r, Record::Reading(x) if Some(x.line) == first_line)).cloned().collect();
                let got = pairs(&after);
                prop_assert_eq!(&got[..], &full[full.len() - got.len()..]);
            }
        }

        /// Every record is accounted for.
        #[test]
        fn every_line_is_counted(bytes in sample_log()) {
            let (_, d) = decode_all(&[&bytes]);
            let s = d.stats();
            prop_assert_eq!(s.lines, s.blank + s.comments + s.headers + s.readings + s.points + s.bad + s.sweep_marks + s.partial_start + s.partial_end);
        }
    }
}

//! The session's own tests: opening, loading in batches, the controls, a live stream, the
//! timeline, inspecting and drawing. (Replacing the source is tested preference by preference
//! in `tests/replace.rs`.)

use super::*;
use sonarmap_core::cluster::Method;
use sonarmap_core::decode::Dialect;
use tiny_skia::Pixmap;

/// A file loaded in slices through the worker's path equals the file opened whole.
#[test]
fn a_file_loaded_in_batches_equals_it_opened_whole() {
    let mut text = String::from("# many sweeps, a bad line, a no-echo\n");
    for sweep in 0..40 {
        let angles: Vec<i32> = if sweep % 2 == 0 { (0..=180).collect() } else { (0..=180).rev().collect() };
        for a in angles {
            let r = if (a / 20) % 2 == 0 { format!("{}", 60 + (a / 20) * 7 + sweep % 3) } else { "0".into() };
            text.push_str(&format!("{a},{r}\n"));
        }
        if sweep == 7 {
            text.push_str("garbage\n");
        }
    }
    let xy = "x,y\n1,1\n2,2\n50,50\n51,51\n";
    for (name, bytes) in [("polar.txt", text.as_bytes()), ("points.csv", xy.as_bytes())] {
        let params = Params::default();
        let whole = Session::open_with(name, bytes, params, DecoderConfig::default()).expect("opens");
        // Batches as records, and as the page takes them: encoded, read straight in.
        for encoded in [false, true] {
            let mut s = Session::loading(name, params);
            let mut loader = sonarmap_core::loader::Loader::new(DecoderConfig::default());
            let mut read = 0;
            let mut take = |s: &mut Session, batch: sonarmap_core::batch::Batch| {
                if encoded {
                    let (_, r) = s.absorb_encoded(&batch.encode(), bytes.len() as f64).expect("a good batch");
                    read = r;
                } else {
                    s.absorb(batch, bytes.len() as f64);
                }
            };
            for slice in bytes.chunks(997) {
                loader.push(slice).expect("text");
                take(&mut s, loader.take_batch());
            }
            loader.finish().expect("text");
            take(&mut s, loader.take_batch());
            s.finish_loading().expect("not empty");
            if encoded {
                assert_eq!(read, bytes.len() as u64);
            }
            assert_eq!(s.sweep_count(), whole.sweep_count(), "{name}");
            assert_eq!(
                sonarmap_core::export::particles_csv(s.analysis(), s.log()),
                sonarmap_core::export::particles_csv(whole.analysis(), whole.log()),
                "{name}"
            );
            assert_eq!(
                sonarmap_core::export::clusters_csv(s.analysis()),
                sonarmap_core::export::clusters_csv(whole.analysis())
            );
            assert_eq!(s.log().stats, whole.log().stats);
            assert_eq!(s.log().bad_lines, whole.log().bad_lines);
        }
    }
    // A damaged batch is an error, never a panic.
    let mut loader = sonarmap_core::loader::Loader::new(DecoderConfig::default());
    loader.push(text.as_bytes()).expect("text");
    let good = loader.take_batch().encode();
    for cut in [0, 3, 40, good.len() / 2, good.len() - 1] {
        let mut s = Session::loading("cut.txt", Params::default());
        assert!(s.absorb_encoded(&good[..cut], 1e6).is_err(), "cut at {cut}");
    }
    let mut longer = good.clone();
    longer.push(0);
    assert!(Session::loading("long.txt", Params::default()).absorb_encoded(&longer, 1e6).is_err());
    let mut empty = Session::loading("empty.txt", Params::default());
    assert!(matches!(empty.finish_loading(), Err(SessionError::Empty { .. })));
}

#[test]
fn demo_opens_with_defaults_and_clusters() {
    let s = Session::demo();
    assert_eq!(s.params(), Params::default());
    assert!(s.rows().len() >= 5, "{:?}", s.rows());
    assert!(s.status().starts_with(&format!("{} particles in 1 sweep", s.log().particle_count())));
}

#[test]
fn controls_change_the_clusters() {
    let mut s = Session::demo();
    let at10 = s.rows().len();
    s.set_threshold(1.0).expect("valid");
    let at1 = s.rows().len();
    s.set_threshold(100.0).expect("valid");
    let at100 = s.rows().len();
    assert!(at1 > at10 && at10 > at100, "{at1} {at10} {at100}");
    s.set_min_weight(50).expect("valid");
    assert!(s.rows().iter().all(|r| r.weight >= 50));
    assert!(s.status().contains("below minimum weight 50"), "{}", s.status());
    assert!(s.set_threshold(0.0).is_err());
    assert_eq!(s.params().threshold_cm(), 100.0);
    s.set_method(Method::Linkage).expect("valid");
    assert_eq!(s.params().method(), Method::Linkage);
}

/// Choices recorded without re-clustering are all applied by one refresh, which ends where
/// the eager setters end; a refused choice is refused at once and changes nothing.
#[test]
fn choices_wait_for_one_refresh_and_are_checked_at_once() {
    let mut s = Session::demo();
    let before = s.rows();
    for t in [3.0, 4.0, 5.0] {
        s.choose(Choice::Threshold(t)).expect("valid");
    }
    s.choose(Choice::MinWeight(2)).expect("valid");
    s.choose(Choice::Estimator(sonarmap_core::cluster::Estimator::Arc)).expect("valid");
    assert_eq!(s.params(), Params::default(), "nothing re-clustered yet");
    assert_eq!(s.rows(), before);
    assert_eq!(s.preferences().params.threshold_cm(), 5.0, "the last value is the choice");
    assert!(s.choose(Choice::Threshold(0.0)).is_err(), "a bad value is refused at once");
    assert!(s.choose(Choice::MinNeighbours(0)).is_err());
    assert_eq!(s.preferences().params.threshold_cm(), 5.0, "a refusal changes nothing");
    assert_eq!(s.refresh().map_err(|e| e.to_string()), Ok(true), "one re-cluster for all of them");
    assert_eq!(s.refresh().map_err(|e| e.to_string()), Ok(false), "then nothing is stale");
    let mut eager = Session::demo();
    eager.set_threshold(5.0).expect("valid");
    eager.set_min_weight(2).expect("valid");
    eager.set_estimator(sonarmap_core::cluster::Estimator::Arc).expect("valid");
    assert_eq!(s.params(), eager.params());
    assert_eq!(s.rows(), eager.rows());
    assert_eq!(s.status(), eager.status());

    // The sweep method where the data needs linkage is refused when chosen, as when set.
    let mut points = Session::open("pts.csv", b"x,y\n0,0\n1,0\n", Params::default()).expect("opens");
    let chose = points.choose(Choice::Method(Method::Sweep)).map_err(|e| e.to_string());
    assert_eq!(chose, points.set_method(Method::Sweep).map_err(|e| e.to_string()));
    assert!(chose.is_err());
    points.choose(Choice::Threshold(2.0)).expect("valid");
    // Any re-analysis catches up with the choices too (here a source replaced).
    points.replace_source(crate::source::Source::demo()).expect("the demo suits linkage");
    assert_eq!(points.params().threshold_cm(), 2.0);
    assert_eq!(points.refresh().map_err(|e| e.to_string()), Ok(false));
}

#[test]
fn xy_files_open_with_linkage() {
    let s = Session::open("pts.csv", b"x,y\n0,0\n1,0\n", Params::default()).expect("opens");
    assert_eq!(s.params().method(), Method::Linkage);
    assert_eq!(s.rows().len(), 1);
}

#[test]
fn empty_and_all_bad_sources_explain_themselves() {
    let e = Session::open("a.txt", b"", Params::default()).unwrap_err();
    assert!(e.to_string().contains("holds no readings"));
    let e = Session::open("b.txt", b"90,x\n91,y\n", Params::default()).unwrap_err();
    assert!(e.to_string().contains("all 2 data lines were bad"), "{e}");
}

#[test]
fn a_live_session_fills_as_bytes_arrive_and_records_them() {
    let mut s = Session::live("fake port", DecoderConfig::default(), Params::default());
    assert!(s.rows().is_empty());
    let stream = b"12.3\n#sonarmap-rig,1.0\n0,50\n1,50.2\n2,50.1\n3,-\n4,80\n5,80.5\n#sweep,1\n5,80\n4,80.2\n";
    let mut t = 0.0;
    for chunk in stream.chunks(5) {
        s.push_bytes(chunk, t);
        t += 100.0;
    }
    assert_eq!(s.log().stats.partial_start, 1);
    assert_eq!(s.dialect(), Dialect::Sonarmap);
    let st = s.rig_status(t);
    assert_eq!(st.readings, 8);
    assert!(st.readings_per_s > 0.0);
    assert_eq!(st.sweeps, 2);
    assert_eq!(st.hello.as_deref(), Some("#sonarmap-rig,1.0"));
    // Persistence Last(3) shows both sweeps; Current only the second.
    assert_eq!(s.rows().len(), 3);
    s.set_persistence(Persistence::Current);
    assert_eq!(s.rows().len(), 1);
    assert_eq!(s.layers().sweep_angle, Some(4.0));
    // The recording replays to the same readings.
    let text = s.recording().expect("recording").to_text();
    let back = Session::open("rec", text.as_bytes(), Params::default()).expect("opens");
    assert_eq!(back.log().readings, s.log().readings);
    assert_eq!(back.recording().map(|r| r.byte_count()), Some(stream.len()));
    s.end_live();
    assert!(!s.is_live());
    assert_eq!(s.push_bytes(b"9,9\n", 1.0), 0);
    // Reconnect: a new stream (its first record dropped as partial), the recording goes on.
    s.resume_live(2000.0);
    s.push_bytes(b"0,5\n3,60\n4,60\n", 2100.0);
    assert_eq!(s.log().stats.partial_start, 2);
    assert_eq!(s.log().stats.readings, 10);
    let text = s.recording().expect("recording").to_text();
    assert!(text.contains("!2000 restart\n"));
    let back = Session::open("rec", text.as_bytes(), Params::default()).expect("opens");
    assert_eq!(back.log().readings, s.log().readings);
    assert_eq!(back.log().stats, s.log().stats);
}

#[test]
fn garbled_bytes_suggest_another_baud_rate() {
    let mut s = Session::live("p", DecoderConfig::default(), Params::default());
    let noise: Vec<u8> = (0..200u32).map(|i| (i * 37 % 256) as u8 | 0x80).collect();
    s.push_bytes(&noise, 0.0);
    let hint = s.baud_hint(9600).expect("a hint");
    assert!(hint.contains("115200"), "{hint}");
    let mut ok = Session::live("p", DecoderConfig::default(), Params::default());
    ok.push_bytes(&b"90,50\n".repeat(20), 0.0);
    assert_eq!(ok.baud_hint(9600), None);
}

#[test]
fn timeline_accumulation_and_poses() {
    let mut text = String::new();
    for k in 0..4 {
        let angles: Vec<i32> = if k % 2 == 0 { (0..=20).collect() } else { (0..=20).rev().collect() };
        for a in angles {
            text.push_str(&format!("{a},{}\n", if a < 10 { 50 } else { 0 }));
        }
    }
    let mut s = Session::open("t", text.as_bytes(), Params::default()).expect("opens");
    assert_eq!(s.sweep_count(), 4);
    s.set_persistence(Persistence::Current);
    s.set_cursor(Some(2));
    assert_eq!(s.cursor(), Some(2));
    assert_eq!(s.rows().iter().map(|r| r.sweep.to_string()).collect::<Vec<_>>(), vec!["2"]);
    s.set_cursor(Some(99));
    assert_eq!(s.cursor(), Some(4));
    s.set_accumulate(Some((1, 3))).expect("ok");
    assert_eq!(s.params().method(), Method::Linkage);
    let rows = s.rows();
    assert_eq!(rows.len(), 1);
    assert_eq!((rows[0].sweep.to_string().as_str(), rows[0].sweeps, rows[0].vantage_points), ("1-3", 3, 1));
    s.set_pose(sonarmap_core::pose::PoseSpan {
        first: 2,
        last: 2,
        pose: sonarmap_core::pose::Pose { x: 500.0, y: 0.0, heading_deg: 0.0 },
    })
    .expect("ok");
    let rows = s.rows();
    assert_eq!(rows.len(), 2, "sweep 2 moved away: two clusters");
    s.clear_poses().expect("ok");
    assert_eq!(s.rows().len(), 1);
    s.set_accumulate(None).expect("ok");
    assert_eq!(s.analysis().groups().len(), 4);
    assert!(s.set_min_neighbours(0).is_err());
}

#[test]
fn inspect_hits_centroids_and_zoom_moves_them() {
    let mut s = Session::demo();
    let view = s.view(800, 500, 1.0);
    let row = s.rows().into_iter().max_by_key(|r| r.weight).expect("a cluster");
    let (x, y) = view.to_px(sonarmap_core::geometry::Point::new(row.x_cm, row.y_cm));
    let hit = s.hit(&view, x + 2.0, y - 2.0).expect("hit");
    assert_eq!(hit, (row.sweep, row.cluster));
    assert_eq!(s.hit(&view, 1.0, 1.0), None);
    s.set_highlight(Some(hit));
    let card = s.card().expect("card");
    assert!(card.contains(&format!("weight {}", row.weight)), "{card}");
    s.zoom_at(800, 500, 1.0, 2.0, x, y);
    let zoomed = s.view(800, 500, 1.0);
    let (zx, zy) = zoomed.to_px(sonarmap_core::geometry::Point::new(row.x_cm, row.y_cm));
    assert!((zx - x).abs() < 0.01 && (zy - y).abs() < 0.01, "the point under the cursor stays");
    s.reset_view();
    assert_eq!(s.view(800, 500, 1.0), view);
}

#[test]
fn comparisons_draw_both_maps_at_the_same_scale() {
    let s = Session::demo();
    let (mut a, mut b) = (Pixmap::new(400, 300).expect("size"), Pixmap::new(400, 300).expect("size"));
    let mut raster = sonarmap_render::Rasterizer::new();
    let (la, lb) = s.render_compare(&mut raster, None, &mut a, &mut b, 1.0).expect("ok");
    assert!(la.starts_with("Before: ") && lb.starts_with("After: 10 cm"), "{la} / {lb}");
    assert_ne!(a.data(), b.data());
    let other = Params::new(20.0, 10, Method::Sweep).expect("valid");
    let (la, lb) = s.render_compare(&mut raster, Some(other), &mut a, &mut b, 1.0).expect("ok");
    assert!(la.starts_with("A: 10 cm · minimum weight 1"), "{la}");
    assert!(lb.starts_with("B: 20 cm · minimum weight 10"), "{lb}");
    let n = |l: &str| l.rsplit(": ").next().and_then(|t| t.split(' ').next()).and_then(|t| t.parse::<usize>().ok());
    assert!(n(&lb) < n(&la), "{la} / {lb}");
}

#[test]
fn render_fills_the_pixmap() {
    let s = Session::demo();
    let mut pm = Pixmap::new(300, 200).expect("size");
    let v = s.render(&mut sonarmap_render::Rasterizer::new(), &mut pm, 1.0);
    assert_eq!(v.max_range_cm, 200.0);
    assert!(pm.pixels().iter().all(|p| p.alpha() == 255));
}

/// Frames drawn from a backdrop are the frames drawn whole, through threshold changes, a zoom,
/// another canvas size, a scene's true objects shown and hidden.
#[test]
fn frames_drawn_from_a_backdrop_are_the_frames_drawn_whole() {
    let mut s = Session::demo();
    let (mut raster, mut fresh) = (sonarmap_render::Rasterizer::new(), sonarmap_render::Rasterizer::new());
    let mut backdrop = Backdrop::default();
    let centre = sonarmap_core::geometry::Point::new(40.0, 80.0);
    let shape = sonarmap_core::truth::Shape::Round { centre, radius: 5.0 };
    let truth = vec![sonarmap_core::truth::TrueObject { label: "can 1".into(), shape, walk: None }];
    for step in 0..14 {
        let (w, h) = if step == 9 { (320, 240) } else { (400, 300) };
        s.choose(Choice::Threshold(2.0 + (step % 5) as f64 * 3.0)).expect("valid");
        s.refresh().expect("re-clusters");
        match step {
            5 => s.zoom_at(w, h, 1.0, 1.5, 100.0, 80.0),
            11 => {
                s.set_truth(truth.clone());
                s.set_show_truth(true);
            }
            13 => s.set_show_truth(false),
            _ => {}
        }
        let (mut a, mut b) = (Pixmap::new(w, h).expect("size"), Pixmap::new(w, h).expect("size"));
        let va = s.render_with(&mut raster, &mut backdrop, &mut a, 1.0);
        let vb = s.render(&mut fresh, &mut b, 1.0);
        assert_eq!(va, vb);
        assert!(a.data() == b.data(), "frame {step}");
        if step == 3 {
            assert!(!format!("{backdrop:?}").contains("kept_marks: 0"), "{backdrop:?}");
        }
    }
}

/// A preview is the last whole frame moved to the current view: the frame itself while the view
/// stays; none before a whole frame or for another canvas size; the next whole frame is exact.
#[test]
fn previews_move_the_last_whole_frame() {
    let mut s = Session::demo();
    let (mut raster, mut fresh) = (sonarmap_render::Rasterizer::new(), sonarmap_render::Rasterizer::new());
    let mut backdrop = Backdrop::default();
    let (mut a, mut b) = (Pixmap::new(400, 300).expect("size"), Pixmap::new(400, 300).expect("size"));
    assert_eq!(s.render_preview(&backdrop, &mut a, 1.0), None, "no whole frame yet");
    let whole = s.render_with(&mut raster, &mut backdrop, &mut a, 1.0);
    assert_eq!(s.render_preview(&backdrop, &mut b, 1.0), Some(whole));
    assert!(a.data() == b.data(), "the view stayed: the whole frame");
    assert_eq!(s.render_preview(&backdrop, &mut Pixmap::new(320, 240).expect("size"), 1.0), None);
    s.zoom_at(400, 300, 1.0, 1.5, 100.0, 80.0);
    let zoomed = s.render_preview(&backdrop, &mut b, 1.0).expect("a preview");
    assert_ne!(zoomed, whole);
    assert!(a.data() != b.data(), "moved");
    s.render_with(&mut raster, &mut backdrop, &mut a, 1.0);
    s.render(&mut fresh, &mut b, 1.0);
    assert!(a.data() == b.data(), "the next whole frame is exact");
}

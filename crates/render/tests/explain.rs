//! Explain mode's marks: the particle placed is joined by a line to the particle it was compared
//! with, the chain's last member, which is not the one read before it when the bridge set a
//! stray echo aside.

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::Params;
use sonarmap_core::log::Log;
use sonarmap_render::{fit_view, marks, style, Layers, Mark};

#[test]
fn the_explain_line_goes_to_the_chain_s_last_member() {
    // An arc at 100 cm with one stray echo at 60 cm (86°) inside it.
    let text: String = (80..=92).map(|a| format!("{a},{}\n", if a == 86 { 60 } else { 100 })).collect();
    let params = Params::default().with_bridge(1).expect("valid");
    let a = Analysis::new(&Log::from_bytes(text.as_bytes()), Scope::PerSweep, params).expect("valid");
    let view = fit_view(&a, 400, 260, 1.0);
    let ps = &a.groups()[0].particles;
    // Step 7 places the 87° echo, compared with the 85° one (the 86° one was set aside).
    let line = |step: usize| {
        let list = marks(&a, &view, Layers { explain: Some(step), ..Layers::default() });
        list.into_iter().find_map(|m| match m {
            Mark::Lines { paths, colour, .. } if colour == style::SWEEP => Some(paths[0].clone()),
            _ => None,
        })
    };
    assert_eq!(line(7), Some(vec![view.to_px(ps[5].pos()), view.to_px(ps[7].pos())]));
    // Without a stray, it is the particle read before.
    assert_eq!(line(5), Some(vec![view.to_px(ps[4].pos()), view.to_px(ps[5].pos())]));
    assert_eq!(line(0), None, "the first particle is compared with nothing");
}

//! The heading from a firm wall: a placement refitted so that a wall heard in
//! [`FIRM_WALL_ECHOES`] echoes or more, and not the points' bearings alone, sets its heading.
//!
//! The search's fits count each reading's error as its own, so a far point heard in many
//! readings outweighs a wall's direction; but a jamb's or a person's bearing is pulled round
//! alike in every reading (a nearer thing's shadow, an arc split in two), while a firm wall gives
//! its direction to about [`super::line::FIRM_WALL_DEG`] (see [`super::line_search`]'s docs).

use super::fit::Pair;
use super::line::{fit_mixed, sight_with, turn, Line, LinePair, Model, FIRM_WALL_ECHOES, TURN_GATE_DEG};
use super::search::{Fit, Landmark, Settings, ACROSS_DEG};

/// A placement by the points alone ([`super::register`]) refitted with the walls it lays onto
/// the map's (`refit`, each point's bearing off by up to [`ACROSS_DEG`] whatever its
/// particles), so a firm wall's direction and not the points' bearings alone sets its heading:
/// a point's arc is shadowed or split alike in every reading (the corridor's second stop came
/// out 2.9° off on its points alone in one seed of 100, its two walls agreeing within 1°).
/// Unchanged when no firm wall ([`FIRM_WALL_ECHOES`]) agrees, or when the refit moves a match
/// beyond the gate.
pub fn polish_with_walls(fit: Fit, stop: (&[Landmark], &[Line]), map: (&[Landmark], &[Line]), s: &Settings) -> Fit {
    let ((_, lines), (_, map_lines)) = (stop, map);
    // Matched where the rig stood: a placement a degree or two off moves a line's offset at
    // the world's origin metres away by centimetres (see [`Line::gap`]).
    let mut ls: Vec<(usize, usize)> = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let near = |k: usize| l.gap(&fit.pose, &map_lines[k]).abs();
        let parallel =
            |k: usize| turn(l.normal_deg + fit.pose.heading_deg, map_lines[k].normal_deg).abs() <= TURN_GATE_DEG;
        let best = (0..map_lines.len())
            .filter(|&k| parallel(k) && near(k) <= s.gate_cm && ls.iter().all(|&(_, j)| j != k))
            .min_by(|&a, &b| near(a).total_cmp(&near(b)));
        ls.extend(best.map(|k| (i, k)));
    }
    if !ls.iter().any(|&(i, k)| firm(&lines[i], &map_lines[k])) {
        return fit;
    }
    let with = Fit { lines: ls, ..fit.clone() };
    refit(&with, stop, map, Model::Landmarks(ACROSS_DEG), s.gate_cm).unwrap_or(fit)
}

/// True when a stop's line and the map's it lies on are both firm walls ([`FIRM_WALL_ECHOES`]).
pub(super) fn firm(a: &Line, b: &Line) -> bool {
    a.weight.min(b.weight) >= FIRM_WALL_ECHOES
}

/// `fit` refitted on its matches and lines by [`fit_mixed`] with `model`, its residual the
/// points' as [`super::search`] reckons it; `None` when that leaves it undetermined or moves a
/// match (a point, or a line where the rig stood) beyond `gate`.
pub(super) fn refit(
    fit: &Fit,
    stop: (&[Landmark], &[Line]),
    map: (&[Landmark], &[Line]),
    model: Model,
    gate: f64,
) -> Option<Fit> {
    let ((points, lines), (map_points, map_lines)) = (stop, map);
    let lp: Vec<LinePair> = fit.lines.iter().map(|&(i, k)| (lines[i], map_lines[k])).collect();
    let pair = |&(i, k): &(usize, usize)| Pair {
        from: points[i].pos,
        to: map_points[k].pos,
        weight: points[i].weight.min(map_points[k].weight),
    };
    let pp: Vec<Pair> = fit.matches.iter().map(pair).collect();
    let pose = fit_mixed(fit.pose, &pp, &lp, model)?;
    let deg = match model {
        Model::Particles(d) | Model::Landmarks(d) => d,
    };
    let within = pp.iter().all(|p| sight_with(&pose, p.from, p.to, deg) <= gate)
        && fit.lines.iter().all(|&(i, k)| lines[i].gap(&pose, &map_lines[k]).abs() <= gate);
    within.then(|| {
        let residual_cm = super::fit::residual(&pose, &super::search::pairs(&fit.matches, points, map_points));
        Fit { pose, residual_cm, ..fit.clone() }
    })
}

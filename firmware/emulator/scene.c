// scene.c: reads the plain scene file and casts the emulated sensor's beam into it.
//
// The file, as `sonarmap simulate --scene PRESET --print-shapes` writes it (src/sim/plain.rs):
//
//   # sonarmap shapes v1
//   name three-cans
//   pose X Y HEADING_DEG
//   beam HALF_WIDTH_DEG RAY_STEP_DEG
//   range MIN_CM MAX_CM
//   specular LIMIT_DEG
//   circle CX CY R            (one per round object)
//   segment AX AY BX BY       (one per wall, and four per box: its faces)
//
// Lines starting with '#' and blank lines are comments. The ray casting repeats the Rust
// simulator's arithmetic step by step (src/sim/sonar.rs: Shapes::ray, offsets, main_lobe), so
// both rigs hear the same range at the same angle; tests/firmware.rs checks that they do.
#include "scene.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

// Distances and cross products below this are zero (the simulator's EPS).
#define EPS 1e-9

static double radians(double deg) { return deg * (M_PI / 180.0); }

// Parses exactly `n` numbers from `s` into `out`; returns 0 when the line holds just those.
static int numbers(const char *s, double *out, int n) {
  for (int i = 0; i < n; i++) {
    char *end;
    errno = 0;
    out[i] = strtod(s, &end);
    if (end == s || errno != 0 || !isfinite(out[i])) return -1;
    s = end;
  }
  while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n') s++;
  return *s == '\0' ? 0 : -1;
}

int scene_read(const char *path, struct scene *sc, char *error, size_t error_len) {
  FILE *f = fopen(path, "r");
  if (!f) {
    snprintf(error, error_len, "cannot open the scene %s: %s", path, strerror(errno));
    return -1;
  }
  memset(sc, 0, sizeof *sc);
  char line[512];
  int lineno = 0;
  int have_magic = 0, have_pose = 0, have_beam = 0, have_range = 0, have_specular = 0;
  while (fgets(line, sizeof line, f)) {
    lineno++;
    if (lineno == 1) {
      have_magic = strncmp(line, "# sonarmap shapes v1", 20) == 0;
      if (!have_magic) break;
      continue;
    }
    if (line[0] == '#' || line[0] == '\n' || line[0] == '\r') continue;
    char word[16];
    int used = 0;
    if (sscanf(line, "%15s%n", word, &used) != 1) continue;
    const char *rest = line + used;
    double v[4];
    int bad = 0;
    if (strcmp(word, "name") == 0) {
      while (*rest == ' ') rest++;
      snprintf(sc->name, sizeof sc->name, "%.*s", (int)strcspn(rest, "\r\n"), rest);
    } else if (strcmp(word, "pose") == 0) {
      bad = numbers(rest, v, 3);
      sc->x = v[0], sc->y = v[1], sc->heading_deg = v[2], have_pose = 1;
    } else if (strcmp(word, "beam") == 0) {
      bad = numbers(rest, v, 2) || v[0] <= 0 || v[1] <= 0;
      sc->half_width_deg = v[0], sc->ray_step_deg = v[1], have_beam = 1;
    } else if (strcmp(word, "range") == 0) {
      bad = numbers(rest, v, 2) || v[1] <= v[0];
      sc->min_range_cm = v[0], sc->max_range_cm = v[1], have_range = 1;
    } else if (strcmp(word, "specular") == 0) {
      bad = numbers(rest, v, 1);
      sc->specular_limit_deg = v[0], have_specular = 1;
    } else if (strcmp(word, "circle") == 0) {
      bad = numbers(rest, v, 3) || v[2] <= 0;
      if (!bad && sc->n_circles == SCENE_MAX_CIRCLES) {
        snprintf(error, error_len, "%s:%d: more than %d round objects", path, lineno, SCENE_MAX_CIRCLES);
        fclose(f);
        return -1;
      }
      if (!bad) sc->circles[sc->n_circles++] = (struct circle){v[0], v[1], v[2]};
    } else if (strcmp(word, "segment") == 0) {
      bad = numbers(rest, v, 4);
      if (!bad && sc->n_segments == SCENE_MAX_SEGMENTS) {
        snprintf(error, error_len, "%s:%d: more than %d faces", path, lineno, SCENE_MAX_SEGMENTS);
        fclose(f);
        return -1;
      }
      double len = hypot(v[2] - v[0], v[3] - v[1]);
      // A zero-length face has no normal and echoes nothing (the simulator skips it too).
      if (!bad && len > EPS) {
        sc->segments[sc->n_segments++] =
            (struct segment){v[0], v[1], v[2], v[3], -(v[3] - v[1]) / len, (v[2] - v[0]) / len};
      }
    } else {
      snprintf(error, error_len, "%s:%d: unknown line \"%.*s\" (expected name, pose, beam, range, specular, circle or segment)",
               path, lineno, (int)strcspn(line, "\r\n"), line);
      fclose(f);
      return -1;
    }
    if (bad) {
      snprintf(error, error_len, "%s:%d: cannot read \"%.*s\"", path, lineno, (int)strcspn(line, "\r\n"), line);
      fclose(f);
      return -1;
    }
  }
  fclose(f);
  if (!have_magic) {
    snprintf(error, error_len, "%s is not a scene file: it must start with \"# sonarmap shapes v1\" "
             "(write one with `sonarmap simulate --scene PRESET --print-shapes`)", path);
    return -1;
  }
  if (!(have_pose && have_beam && have_range && have_specular)) {
    snprintf(error, error_len, "%s: the pose, beam, range and specular lines are all required", path);
    return -1;
  }
  return 0;
}

static double cross(double ux, double uy, double vx, double vy) { return ux * vy - uy * vx; }

// The distance along one ray to the nearest surface if that surface echoes it back, else -1.
// A face met more steeply than the specular limit reflects the sound away and still hides what
// is behind it, so the ray hears nothing.
static double ray(const struct scene *sc, double bearing_deg) {
  double a = radians(bearing_deg);
  double dx = cos(a), dy = sin(a);
  double cos_limit = cos(radians(sc->specular_limit_deg));
  double best = 0;
  int have_best = 0, best_echoes = 0;
  for (size_t i = 0; i < sc->n_segments; i++) {
    const struct segment *g = &sc->segments[i];
    double ex = g->bx - g->ax, ey = g->by - g->ay;
    double denom = cross(dx, dy, ex, ey);
    if (fabs(denom) < EPS) continue;  // the ray runs along the face
    double aox = g->ax - sc->x, aoy = g->ay - sc->y;
    double t = cross(aox, aoy, ex, ey) / denom, s = cross(aox, aoy, dx, dy) / denom;
    if (s >= 0.0 && s <= 1.0 && t > EPS && !(have_best && best <= t)) {
      best = t, have_best = 1, best_echoes = fabs(dx * g->nx + dy * g->ny) >= cos_limit;
    }
  }
  for (size_t i = 0; i < sc->n_circles; i++) {
    const struct circle *c = &sc->circles[i];
    double fx = sc->x - c->cx, fy = sc->y - c->cy;
    double b = fx * dx + fy * dy;
    double disc = b * b - (fx * fx + fy * fy - c->r * c->r);
    if (disc >= 0.0) {
      double root = sqrt(disc);
      // The near side, or the far side when the rig stands inside the circle.
      double t = -b - root > EPS ? -b - root : -b + root;
      if (t > EPS && !(have_best && best <= t)) best = t, have_best = 1, best_echoes = 1;
    }
  }
  return have_best && best_echoes ? best : -1.0;
}

double scene_range(const struct scene *sc, double angle_deg) {
  double world = sc->heading_deg + angle_deg;
  double step = sc->ray_step_deg;
  long n = (long)floor(sc->half_width_deg / step + 1e-9);
  double nearest = -1.0;
  for (long k = 0; k <= n; k++) {
    double o = k * step;
    for (int side = 0; side < (o == 0.0 ? 1 : 2); side++) {
      double t = ray(sc, world + (side ? -o : o));
      if (t >= 0 && (nearest < 0 || t < nearest)) nearest = t;
    }
  }
  if (nearest < 0 || nearest < sc->min_range_cm || nearest > sc->max_range_cm) return -1.0;
  return nearest;
}

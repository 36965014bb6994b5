// scene.h: the 2D scene the emulated HC-SR04 listens to, and the beam model.
//
// The scene is not described here: it is read from the plain text that
// `sonarmap simulate --scene PRESET --print-shapes` prints, so the emulated rig and the page's
// simulated rig stand in the same room (one object surface per line; see scene.c). The beam
// model is the simulator's noise-free main lobe (src/sim/sonar.rs, `SonarConfig::ideal`): rays
// every ray_step_deg across +-half_width_deg, the nearest surface on each ray, flat faces echoing
// only within specular_limit_deg of their normal, the nearest echoing ray wins, and a range
// outside [min_range_cm, max_range_cm] is no echo.
#ifndef SONARMAP_EMULATOR_SCENE_H
#define SONARMAP_EMULATOR_SCENE_H

#include <stddef.h>

#define SCENE_MAX_SEGMENTS 4096
#define SCENE_MAX_CIRCLES 1024

struct segment {
  double ax, ay, bx, by;  // the ends, cm
  double nx, ny;          // the unit normal
};

struct circle {
  double cx, cy, r;  // centre and radius, cm
};

struct scene {
  char name[64];
  double x, y, heading_deg;  // the rig's pose (the scene's first pose)
  double half_width_deg, ray_step_deg, min_range_cm, max_range_cm, specular_limit_deg;
  struct segment segments[SCENE_MAX_SEGMENTS];
  size_t n_segments;
  struct circle circles[SCENE_MAX_CIRCLES];
  size_t n_circles;
};

// Reads a scene file. Returns 0, or -1 with a message (naming the file and line) in `error`.
int scene_read(const char *path, struct scene *scene, char *error, size_t error_len);

// The range (cm) the sensor hears with its axis at servo angle `angle_deg` (the rig's own
// convention: 0 = right, 90 = ahead), or a negative number for no echo.
double scene_range(const struct scene *scene, double angle_deg);

#endif

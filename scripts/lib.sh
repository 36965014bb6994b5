# Shared helpers for the scripts in this folder. Source it; do not run it.
# Every install step checks first and skips what is already there, so re-runs are fast.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="$HOME/.cargo/bin:$PATH"

say() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }
die() { printf 'error: %s\n' "$*" >&2; exit 1; }

# The wasm-bindgen version pinned in Cargo.lock: the CLI must match it exactly.
wasm_bindgen_version() {
  awk '/^name = "wasm-bindgen"$/ { getline; gsub(/"/, "", $3); print $3; exit }' "$ROOT/Cargo.lock"
}

as_root() {
  if [ "$(id -u)" = 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
    die "need root to run: $* (install it by hand, or run as root)"; fi
}

# Installs the Debian packages of the list that are missing (as root, or through sudo), or stops
# with their names: never a silent skip.
ensure_debian_packages() {
  local missing=() p aptlog
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  command -v apt-get >/dev/null || die "need the Debian packages: ${missing[*]} (no apt-get here)"
  say "installing Debian's ${missing[*]}"
  aptlog="$(mktemp)"
  if ! { as_root apt-get update -qq && DEBIAN_FRONTEND=noninteractive as_root \
    apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$aptlog" 2>&1; then
    cat "$aptlog" >&2
    rm -f "$aptlog"
    die "could not install the Debian packages ${missing[*]}"
  fi
  rm -f "$aptlog"
}

ensure_rust_target() {
  command -v cargo >/dev/null || die "cargo not found: install Rust with rustup first (https://rustup.rs)"
  if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
    say "adding the wasm32-unknown-unknown target"
    rustup target add wasm32-unknown-unknown
  fi
}

# The wasm-bindgen CLI version the build expects. It must equal the crate's version in
# Cargo.lock (pinned with `=` in crates/web/Cargo.toml): bump both together.
WASM_BINDGEN_VERSION=0.2.130

ensure_wasm_bindgen() {
  local want have
  want="$(wasm_bindgen_version)"
  [ -n "$want" ] || die "no wasm-bindgen in Cargo.lock"
  [ "$want" = "$WASM_BINDGEN_VERSION" ] || die "Cargo.lock has wasm-bindgen $want but scripts/lib.sh expects $WASM_BINDGEN_VERSION: update WASM_BINDGEN_VERSION"
  have="$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)"
  if [ "$have" != "$want" ] || ! command -v wasm-bindgen-test-runner >/dev/null; then
    say "installing wasm-bindgen-cli $want (found: ${have:-none}); this takes about 8 minutes once"
    # Not --locked: the registry lacks one of the CLI's locked dependencies.
    cargo install wasm-bindgen-cli --version "$want" --no-default-features --force
  fi
}

ensure_chromium() {
  if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
    command -v apt-get >/dev/null || die "chromium and chromedriver are needed; install them with your package manager"
    say "installing Debian's chromium and chromium-driver"
    as_root apt-get update -qq
    DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq chromium chromium-driver >/dev/null
  fi
  export CHROMEDRIVER="${CHROMEDRIVER:-$(command -v chromedriver)}"
  export CHROMIUM="${CHROMIUM:-$(command -v chromium)}"
}

ensure_node_packages() {
  command -v npm >/dev/null || die "node and npm are needed for the end-to-end tests (apt-get install nodejs npm)"
  local dir="$ROOT/tests/e2e"
  if [ ! -d "$dir/node_modules/playwright-core" ] || [ ! -x "$dir/node_modules/.bin/wasm-opt" ] \
    || [ ! -f "$dir/node_modules/axe-core/axe.min.js" ] || [ ! -x "$dir/node_modules/.bin/terser" ] \
    || [ "$dir/package-lock.json" -nt "$dir/node_modules/.package-lock.json" ]; then
    say "installing the npm packages (playwright-core: no browser download; binaryen's wasm-opt, itself wasm; axe-core; terser)"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
  fi
}

# wasm-bindgen's glue for the module cargo last built with profile $2 (default web), into $1,
# and the module optimised by wasm-opt with $3 (default -Oz: made smaller).
bindgen_and_optimise() {
  local out="$1" profile="${2:-web}" level="${3:--Oz --converge}"
  wasm-bindgen --target web --no-typescript --out-dir "$out" --out-name sonarmap \
    "$ROOT/target/wasm32-unknown-unknown/$profile/sonarmap_web.wasm"
  # Size: binaryen's optimiser from npm (no binary download) takes a third off the module.
  # --converge (optimise again until nothing changes) takes 0.4 kB more off the gzipped module for
  # about ten seconds more. Tried and left out: -O3 and -O4 (larger), -Os (0.4 kB larger
  # gzipped), --gufa, --zero-filled-memory, --memory-packing (nothing), --flatten --rereloop
  # (0.7 kB smaller, but it restructures the hot loops' control flow). --low-memory-unused (3.3 kB raw, 0.9 kB
  # gzipped): lets it fold constant offsets into loads and stores, on the promise that nothing
  # lives in the first 1 KB of memory; there rustc's layout puts the far end of the 1 MB stack,
  # which a run reaches only by overflowing it (already a crash).
  local opt="$ROOT/tests/e2e/node_modules/.bin/wasm-opt"
  if [ -x "$opt" ]; then
    say "optimising ${out#"$ROOT/"}/sonarmap_bg.wasm (wasm-opt $level)"
    # shellcheck disable=SC2086 # $level is a list of flags
    "$opt" --low-memory-unused $level --strip-producers --strip-debug \
      --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext --enable-simd \
      --enable-reference-types --enable-multivalue --enable-mutable-globals \
      "$out/sonarmap_bg.wasm" -o "$out/sonarmap_bg.wasm"
  else
    say "wasm-opt is not installed (./scripts/setup installs it): the module is left unoptimised"
  fi
  # The glue, minified (terser from npm: plain JavaScript, no binary): 65 kB of generated
  # bindings with long names and comments, the second largest file of the page. Its exports
  # keep their names; the page imports them by name.
  local terser="$ROOT/tests/e2e/node_modules/.bin/terser"
  if [ -x "$terser" ]; then
    "$terser" "$out/sonarmap.js" --module --compress --mangle --output "$out/sonarmap.js"
  else
    say "terser is not installed (./scripts/setup installs it): the JS glue is left as generated"
  fi
  # The imports' hashed names (200 of them, in the module and in the glue) made short: 6.6 kB
  # of the gzipped page. The script checks the glue before it changes anything (see it).
  if command -v node >/dev/null; then
    node "$ROOT/scripts/short-imports.mjs" "$out/sonarmap_bg.wasm" "$out/sonarmap.js"
  fi
}

# Builds the page's wasm module (crate sonarmap-web in crates/web: the web shell over the other
# crates) and its JS glue into www/pkg, the large-file worker's module (feature `worker`: the
# slice-by-slice reader and clustering ahead stay out of the page's download; feature `poses`:
# the pose search, likewise; with feature `objects`, the object memory that www/objects.js
# runs) into www/pkg/worker, its clusterer's (the same, built for speed) into www/pkg/ahead, and the
# benchmark page's module (feature `bench`: the suite) into www/pkg/bench. The later builds recompile only the web crate (and the bench crate).
build_web() {
  say "building the page (release wasm + wasm-bindgen)"
  # `cargo rustc --crate-type cdylib`: the crate is also an rlib (for its browser tests), and
  # cargo builds a crate that is an rlib without LTO, which costs the page 85 kB (raw).
  (cd "$ROOT" && cargo rustc --profile web -p sonarmap-web --lib --target wasm32-unknown-unknown --crate-type cdylib)
  rm -rf "$ROOT/www/pkg"
  # --ignore-implicit-traps for the page only (0.2 kB gzipped): binaryen may then move or drop
  # a load whose only effect would be a trap, which safe Rust never relies on (its panics are
  # explicit `unreachable`s, which stay). Not --traps-never-happen: that may drop the panic
  # hook's call before an `unreachable`. -ocimfs 25 (binaryen inlines a function with one caller
  # only up to that size; by default at any size): 0.8 kB gzipped less (2026-12-22, issue 19's
  # poses; 15: 0.76, 20: 0.78, 30: 0.6, 50: 0.58, 100: 0.41, 0: 0.3 kB). Rust's LLVM has inlined
  # the one-caller functions it found worth it already, so the hot loops are as they were.
  # --generate-global-effects first (what each function may do, for the later passes): 52 B more.
  bindgen_and_optimise "$ROOT/www/pkg" web "--generate-global-effects -Oz --converge --ignore-implicit-traps -ocimfs 25"
  # With feature poses: the same worker, started for "Estimate poses", runs the pose search;
  # with feature objects, the objects worker (www/objects.js) runs the object memory in it.
  say "building the large-file worker's module (features worker, poses, objects)"
  (cd "$ROOT" && cargo rustc --profile web -p sonarmap-web --lib --target wasm32-unknown-unknown --crate-type cdylib --features worker,poses,objects)
  bindgen_and_optimise "$ROOT/www/pkg/worker"
  # The clusterer of the large-file worker (www/worker.js starts it beside the reader) is built
  # for speed (profile release: the core at opt-level 3, wasm-opt -O3): it is not part of the
  # page's download, and clustering at the web profile's `z` made it the load's second
  # largest share. The reader keeps the web profile's decoder, the one the load's floor times.
  say "building the clusterer's module (feature worker, for speed)"
  (cd "$ROOT" && cargo rustc --profile release -p sonarmap-web --lib --target wasm32-unknown-unknown --crate-type cdylib --features worker)
  bindgen_and_optimise "$ROOT/www/pkg/ahead" release -O3
  say "building the benchmark page's module (feature bench)"
  (cd "$ROOT" && cargo rustc --profile web -p sonarmap-web --lib --target wasm32-unknown-unknown --crate-type cdylib --features bench)
  bindgen_and_optimise "$ROOT/www/pkg/bench"
  # The build's version for the service worker (www/sw.js imports it): a new build is a new
  # worker and a new cache, and the old cache is deleted.
  local version
  version="$(cat "$ROOT/www/pkg/sonarmap_bg.wasm" "$ROOT/www/pkg/sonarmap.js" "$ROOT/www/pkg/worker/sonarmap_bg.wasm" \
    "$ROOT/www/pkg/worker/sonarmap.js" "$ROOT/www/pkg/ahead/sonarmap_bg.wasm" "$ROOT/www/pkg/ahead/sonarmap.js" |
    sha256sum | cut -c1-16)"
  printf "// Written by build_web (scripts/lib.sh): this build's version, for www/sw.js.\nself.SONARMAP_BUILD = '%s';\n" \
    "$version" >"$ROOT/www/pkg/build.js"
}

#!/usr/bin/env bash
# benches/ab/run.sh OLD_REVISION [ROUNDS]: the spread benchmark's dry what-ifs, this checkout
# against an older revision, in one process (see ab.rs). Builds both (release, no app), a few
# minutes; leaves nothing behind but the build folder (target/ab).
set -euo pipefail
old_rev=${1:?usage: benches/ab/run.sh OLD_REVISION [ROUNDS]}
rounds=${2:-10}
root=$(git rev-parse --show-toplevel)
work=$(mktemp -d)
cleanup() {
    git -C "$root" worktree remove --force "$work/old" >/dev/null 2>&1 || true
    rm -rf "$work"
}
trap cleanup EXIT
git -C "$root" worktree add --detach -q "$work/old" "$old_rev"
# Cargo links two copies of one package only under versions it deems incompatible.
sed -i '0,/^version = .*/s//version = "0.99.0"/' "$work/old/Cargo.toml"
mkdir -p "$work/ab/src"
cp "$root/benches/ab/ab.rs" "$work/ab/src/main.rs"
cat > "$work/ab/Cargo.toml" <<TOML
[package]
name = "emberpath-ab"
version = "0.1.0"
edition = "2024"

[dependencies]
new = { package = "emberpath", path = "$root", default-features = false }
old = { package = "emberpath", path = "$work/old", default-features = false }

[profile.release]
debug = "line-tables-only"

[workspace]
TOML
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target/ab}" \
    cargo run --release --manifest-path "$work/ab/Cargo.toml" -- "$rounds"

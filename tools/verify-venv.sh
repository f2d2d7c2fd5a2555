# Sourced by tools/verify-outputs.sh and tools/rerun-screenshots.sh: the cached virtual
# environment with the third-party readers (Python `mcap`, the Rerun command line and viewer),
# made once. Sets VENV.
#
# The reader versions the checks were written against: rerun-sdk must match the `rerun` crate.
RERUN_VERSION=0.36.3
MCAP_VERSION=1.6.0
VENV="${CAGEWEAR_VERIFY_VENV:-$HOME/.cache/cagewear/verify-venv}"
stamp="$VENV/.cagewear-rerun-$RERUN_VERSION-mcap-$MCAP_VERSION"
if [ ! -f "$stamp" ]; then
    echo "installing rerun-sdk==$RERUN_VERSION and mcap==$MCAP_VERSION into $VENV"
    rm -rf "$VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install --quiet --disable-pip-version-check \
        "rerun-sdk==$RERUN_VERSION" "mcap==$MCAP_VERSION"
    "$VENV/bin/rerun" analytics disable >/dev/null 2>&1 || true
    touch "$stamp"
fi

#!/bin/sh
# Seeds the fuzz corpora from the shipped robots and scenarios.
set -e
cd "$(dirname "$0")/.."
mkdir -p fuzz/corpus/urdf fuzz/corpus/motors fuzz/corpus/scenario fuzz/corpus/states
cp robots/*.urdf fuzz/corpus/urdf/
cp robots/*.motors.yaml fuzz/corpus/motors/
cp scenarios/*.yaml fuzz/corpus/scenario/
printf '[{"q": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6], "qd": [0, 0, 0, 0, 0, 0], "qdd": [1, 1, 1, 1, 1, 1]}]\n' \
  > fuzz/corpus/states/ur5.json

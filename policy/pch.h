// Precompiled for every policy/ source: torch/torch.h alone is slow to parse
// (bench/results/README.md, "CPU runtime").
#pragma once
#include <torch/torch.h>

// Precompiled for every policy/ source: torch/torch.h alone costs ~15 s a file.
#pragma once
#include <torch/torch.h>

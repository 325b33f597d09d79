#pragma once
// Placeholder until the reader/writer land (see dataset.hpp for the interface).

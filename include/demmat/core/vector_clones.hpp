#pragma once
// Function multi-versioning for the plain loops the compiler vectorises (the integrators'
// passes over the arrays' components): a clone per x86 vector width, chosen when the program
// loads for the CPU it runs on, so the portable build uses AVX2 or AVX-512 where the CPU has
// them. Every clone gives the same bits: no fused multiply-add (the engine is built with
// -ffp-contract=off), and each lane does one component's arithmetic. Elsewhere (ARM, other
// compilers) the one portable version.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__ELF__)
#define DEMMAT_VECTOR_CLONES [[gnu::target_clones("default", "avx2", "avx512f")]]
#else
#define DEMMAT_VECTOR_CLONES
#endif

# conformance: synthesis held against OpenSubdiv, bit-exactness checksums.

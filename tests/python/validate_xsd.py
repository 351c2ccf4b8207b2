"""Validates XML files against an XSD with the `xmlschema` package (an independent validator).

Usage: validate_xsd.py SCHEMA.xsd FILE...; prints `valid FILE` or `invalid FILE: REASON`
per file, and exits 1 when the schema itself is not a valid XSD 1.0 schema.
"""

import sys

import xmlschema


def main(argv):
    try:
        schema = xmlschema.XMLSchema10(argv[0])
    except xmlschema.XMLSchemaException as e:
        print(f"schema {argv[0]} is not valid XSD 1.0: {e}")
        return 1
    for path in argv[1:]:
        error = next(iter(schema.iter_errors(path)), None)
        if error is None:
            print(f"valid {path}")
        else:
            reason = " ".join(str(error.reason or error.message).split())
            print(f"invalid {path}: {reason} (at {error.path})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

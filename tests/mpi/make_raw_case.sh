#!/bin/sh
# make_raw_case.sh UMBRA INPUT DIR NAME
#
# A raw-encoded copy of INPUT for umbra-mpi's row-by-row brick reads:
# DIR/NAME.nrrd (umbra convert: NRRD, raw encoding, data after the header)
# and DIR/NAME.mhd, a MetaImage header for the same voxels (HeaderSize =
# -1: the data is the file's last bytes).
set -eu
umbra=$1; input=$2; dir=$3; name=$4
mkdir -p "$dir"
"$umbra" convert "$input" "$dir/$name.nrrd"
info=$("$umbra" info "$dir/$name.nrrd" --json)
dims=$(printf '%s' "$info" | python3 -c 'import json,sys; d=json.load(sys.stdin); print(*d["dims"])')
type=$(printf '%s' "$info" | python3 -c 'import json,sys
t=json.load(sys.stdin)["type"]
print({"uint8":"MET_UCHAR","int8":"MET_CHAR","uint16":"MET_USHORT","int16":"MET_SHORT","uint32":"MET_UINT","int32":"MET_INT","float32":"MET_FLOAT","float64":"MET_DOUBLE"}[t])')
spacing=$(printf '%s' "$info" | python3 -c 'import json,sys; d=json.load(sys.stdin); print(*d["spacing"])')
cat > "$dir/$name.mhd" <<EOT
ObjectType = Image
NDims = 3
DimSize = $dims
ElementSpacing = $spacing
ElementType = $type
BinaryDataByteOrderMSB = False
HeaderSize = -1
ElementDataFile = $name.nrrd
EOT

"""What we ask of a vehicle and its controller: modes, stability, maps, root loci, ride,
tracking, curving, power, margins, the scorecard and the comparison of designs."""

"""The claim-by-claim reproduction of the ICCAS 2003 paper."""

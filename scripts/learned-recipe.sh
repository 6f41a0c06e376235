# The recipe of the shipped learned fits (docs/fit.md, "Learned densities"), sourced by make-tables.sh,
# fit-timing.sh, fit-penalty-study.sh, fit-prior-study.sh and fit-floor-study.sh so that they use one recipe:
# - a tabulated density with knots chosen by AICc among 6, 9, 13, 20, fitted monotone and then its steps released
#   (it may rise again where a table asks for a shoulder), with the smoothness penalty of fit-penalty-study.sh;
# - Smith height-correlated shadowing of the density's own Lambda;
# - the rough-diffuse volume lobe (its roughness dropped where it goes to 0) with a share of single scattering
#   whose phase function's asymmetry is fitted too (dropped where the share goes to 0);
# - a prior on n (the index of road binders and aggregates, docs/fit.md "Index prior") and S1 weighted in the
#   objective.
LEARNED_PRIOR_MEAN=1.6
LEARNED_PRIOR_SIGMA=0.03
# The model alone (for the study of its limit, fit-floor-study.sh), everything but the prior (for studies of the
# prior), then the whole recipe.
LEARNED_MODEL=(--model tabulated --density-steps free --volume rough_diffuse --single-scattering --phase-asymmetry
               --shadowing smith_height_correlated)
LEARNED_WITHOUT_PRIOR=("${LEARNED_MODEL[@]}" --weight-s1 10)
LEARNED_RECIPE=("${LEARNED_WITHOUT_PRIOR[@]}" --index-prior "$LEARNED_PRIOR_MEAN" "$LEARNED_PRIOR_SIGMA")
# The prior as the documents print it.
LEARNED_PRIOR_TEXT="N($LEARNED_PRIOR_MEAN, $LEARNED_PRIOR_SIGMA²)"

% hitting.lp -- the master of the hitting set (seeplan.planning.hitting):
% the fewest objects that hit every core and every cut found so far.
% No C+ law: an optimisation over objects only (base program, with bound.lp).
%
% Input : object/1; decided/1 (bound.lp); constraints added at run time:
%         cores (no plan of the shortest length is proven unless one of
%         these objects is chosen) and cuts (a shorter plan, not refuted
%         unless one of its failing bases is decided).
% Output: chosen/1, the fewest.

#program base.
{ chosen(X) : object(X) }.
#minimize { 1,X : chosen(X) }.
#show chosen/1.

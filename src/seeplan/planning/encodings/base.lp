% base.lp -- sorts and the initial state.
%
% Input  (facts from seeplan.planning.facts, program base):
%   object/1, cell/1, orient/1, in_front/2  (in_front(C1,C2): C1 is in front of C2)
%   init_at/2, init_ori/2                   (the initial state)
% Output: loc/1, is_at/3 and ori_is/3 at time 0.
%
% Fluents of the C+ description are functional: is_at(obj)=loc is the atom
% is_at(Obj,Loc,T) and ori_is(obj)=orient the atom ori_is(Obj,Orient,T).

#program base.

% Locations are grid cells or other objects.
loc(L) :- cell(L).
loc(O) :- object(O).

% 0: is_at(obj)=loc, ori_is(obj)=orient  -- the initial state of the query.
is_at(O,L,0)  :- init_at(O,L).
ori_is(O,R,0) :- init_ori(O,R).

#show move/4.

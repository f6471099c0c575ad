% state.lp -- derived fluents and state constraints, one copy per time point.
%
% Input : is_at/3 (program step or base), object/1, cell/1
% Output: below(L,O,T)  is_below(L,O): L is under O, directly or through a stack
%         tcell(O,C,T)  the grid cell C under O's stack

#program state(t).

% caused is_below(L,O) if is_at(O)=L
below(L,O,t) :- is_at(O,L,t).
% caused is_below(L,O) if is_at(O)=P & is_below(L,P)
below(L,O,t) :- is_at(O,P,t), object(P), below(L,P,t).

% The table cell of an object: the cell below it.
tcell(O,C,t) :- below(C,O,t), cell(C).

% caused false if is_at(obj)=loc & is_at(obj')=loc   (obj /= obj')
:- is_at(O,L,t), is_at(O2,L,t), O < O2.
% caused false if is_below(obj,obj)
:- below(O,O,t), object(O).
